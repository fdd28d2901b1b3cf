# (module not written yet)
