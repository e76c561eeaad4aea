"""The one error every generator raises for inputs no profile of its kind can join."""


class InfeasibleError(ValueError):
    """The requested motion cannot be generated; the message is a sentence saying why."""
