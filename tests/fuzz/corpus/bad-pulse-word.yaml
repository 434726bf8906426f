name: pulse-word
title: "misspelt matched"
input: {pulse_width: mached}
