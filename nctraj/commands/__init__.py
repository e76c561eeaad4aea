"""One module per ``nctraj`` command; each defines a click command named ``command``."""
