"""Errors raised for bad input: each names the file, the field and what is allowed."""


class InputError(ValueError):
    """Bad content of an input file or argument.

    Parameters
    ----------
    source : str or pathlib.Path
        The file (or argument) holding the bad value.
    field : str
        The key, line or table at fault.
    allowed : str
        What is wrong and what is allowed.
    """

    def __init__(self, source, field, allowed):
        self.source, self.field, self.allowed = str(source), field, allowed
        super().__init__(f"{source}: {field}: {allowed}")
