name: syntax-quote
title: "unterminated
