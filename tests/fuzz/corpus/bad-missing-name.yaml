title: "no name"
models: [complete]
