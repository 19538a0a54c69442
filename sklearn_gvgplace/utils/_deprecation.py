"""Old public names that still resolve, with a warning, after a rename."""

import functools
import sys
import warnings

__all__ = ["renamed_names_getattr", "renamed_parameter"]


def renamed_names_getattr(module_name, renamed, *, since, removed, stacklevel=2):
    """A module ``__getattr__`` (PEP 562) that serves renamed public names.

    ``renamed`` maps each old name to its new one. Reading an old name warns
    with a :class:`FutureWarning` (scikit-learn's category for deprecations)
    once per name (``from m import old`` reads the name twice) and returns
    the object under its new name; any other name raises
    :class:`AttributeError`.
    """
    warned = set()

    def __getattr__(name):
        if name in renamed:
            new = renamed[name]
            if name in warned:
                return getattr(sys.modules[module_name], new)
            warned.add(name)
            warnings.warn(
                f"{module_name}.{name} was renamed {new} in version {since} "
                f"(one, American, spelling for the API, as in scikit-learn); "
                f"the old name will be removed in {removed}.",
                FutureWarning,
                stacklevel=stacklevel,
            )
            return getattr(sys.modules[module_name], new)
        raise AttributeError(f"module {module_name!r} has no attribute {name!r}")

    return __getattr__


def renamed_parameter(old, new, *, since, removed):
    """Decorator: accept keyword ``old`` for a parameter now called ``new``."""

    def decorate(func):
        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            if old in kwargs:
                if new in kwargs:
                    raise TypeError(
                        f"{func.__name__}() got both {old!r} and its new name {new!r}."
                    )
                warnings.warn(
                    f"{func.__name__}({old}=...) was renamed {new} in version "
                    f"{since}; the old keyword will be removed in {removed}.",
                    FutureWarning,
                    stacklevel=2,
                )
                kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return wrapper

    return decorate
