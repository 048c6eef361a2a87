# One episode from the arena's own start, no sensor noise.
count: 1
