name: alias
title: "aliases are refused"
time: &t {end: 0.2}
solver: *t
