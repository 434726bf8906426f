name: Amplitude Sweep
title: "a name that is not a directory name"
