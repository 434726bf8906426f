name: quoted
title: "a quoted number is a string"
time: {end: "0.2"}
