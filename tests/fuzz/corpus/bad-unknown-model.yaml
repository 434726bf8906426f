name: typo-model
title: "unknown model"
models: [complete, reduce]
