name: empty-models
title: "no model"
models: []
