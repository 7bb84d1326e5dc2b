"""The ``sb3-fer`` command line."""
