name: tag
title: "tags are refused"
input: {amplitude: !!float 10}
