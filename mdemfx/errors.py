"""The errors mdemfx raises on purpose; each message names the thing and what is allowed."""


class InputError(ValueError):
    """An input value outside what the model allows; the message names it and the allowed range."""


class MeshError(InputError):
    """A mesh file or geometry that mdemfx cannot use, with the reason."""


class EngineError(RuntimeError):
    """A run that cannot go on (non-finite forces, blow-up), with the step and the cluster."""
