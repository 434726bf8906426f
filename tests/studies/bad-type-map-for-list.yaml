name: map-list
title: "a mapping where a list is needed"
models: {complete: true}
