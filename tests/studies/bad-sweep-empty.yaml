name: sweep-empty
title: "a sweep with neither grid nor zip"
sweep: {}
