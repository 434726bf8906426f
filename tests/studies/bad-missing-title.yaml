name: no-title
