name: two-docs
title: "two documents"
---
name: second
