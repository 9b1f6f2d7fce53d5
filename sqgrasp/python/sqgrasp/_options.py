"""Options objects from keyword arguments (shared by the wrappers)."""


def merge_options(cls, options, kwargs, name):
    """An options object: `options` (or the defaults) with `kwargs` applied.

    Unknown keys raise TypeError naming the known options; bad values raise
    ValueError where the C++ validator runs.
    """
    if options is None:
        return cls(**kwargs)
    if not isinstance(options, cls):
        raise TypeError(f"{name} must be a {cls.__name__}, got {type(options).__name__}")
    if not kwargs:
        return options
    merged = cls()
    for key in dir(options):
        if not key.startswith("_") and not callable(getattr(options, key)):
            setattr(merged, key, getattr(options, key))
    for key, value in kwargs.items():
        if key.startswith("_") or not hasattr(merged, key):
            cls(**{key: value})  # raises TypeError naming the known options
        setattr(merged, key, value)
    return merged
