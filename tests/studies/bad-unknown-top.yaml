name: typo
title: "a misspelt top-level key"
descripton: "one letter missing"
