"""quadfill: the sketch-and-fill retopology editor (a view and commands over :mod:`quadcore`)."""
