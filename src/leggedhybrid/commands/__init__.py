"""Subcommands of ``leggedhybrid``: one module per robot (and the demo).

Each module defines ``register(subparsers)`` and an integer ``ORDER``;
:mod:`leggedhybrid.cli` finds them all, so a new study adds a module here and
touches nothing else.
"""
