"""Options objects from keyword arguments (shared by the wrappers)."""


def set_option(options, key, value, owner):
    """setattr(options, key, value), a value of the wrong kind a ValueError naming it."""
    try:
        setattr(options, key, value)
    except TypeError as error:
        if "incompatible function arguments" not in str(error):
            raise  # the setter's own message
        default = getattr(type(options)(), key)
        raise ValueError(
            f"{owner}: {key} is {value!r} ({type(value).__name__}), which is not a value of its "
            f"kind; pass one like its default, {default!r} (counts and seeds are non-negative "
            "integers)") from None


def merge_options(cls, options, kwargs, name):
    """A new options object: `options` (or the defaults) with `kwargs` applied.

    The caller's `options` is never changed. Unknown keys raise TypeError
    naming the known options; a value of the wrong kind raises ValueError;
    bad values raise ValueError where the C++ validator runs.
    """
    if options is None:
        return cls(**kwargs)
    if not isinstance(options, cls):
        raise TypeError(f"{name} must be a {cls.__name__}, got {type(options).__name__}")
    merged = cls()
    for key in dir(options):
        if key.startswith("_") or callable(getattr(options, key)):
            continue
        descriptor = getattr(cls, key, None)
        if isinstance(descriptor, property) and descriptor.fset is None:
            continue  # derived, read-only
        setattr(merged, key, getattr(options, key))
    for key, value in kwargs.items():
        if key.startswith("_") or not hasattr(merged, key):
            cls(**{key: value})  # raises TypeError naming the known options
        set_option(merged, key, value, cls.__name__)
    return merged
