name: word
title: "a word where a number is needed"
params:
  M: heavy
