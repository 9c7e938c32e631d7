"""``python -m mixervib``: the command line, as the ``mixervib`` script runs it."""

from mixervib.cli import main

if __name__ == "__main__":  # not when a spawned worker process imports this module
    raise SystemExit(main())
