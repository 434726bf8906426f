name: minimal
title: "defaults only: one job"
