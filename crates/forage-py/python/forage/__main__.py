"""`python -m forage ...` and the wheel's `forage` command: the forage command
line (the same Rust program as `cargo install --path crates/forage`), run
in this process."""

import os
import signal
import sys


def main(argv=None):
    """Runs the forage command line on `argv` (default: `sys.argv[1:]`) and
    exits with its status."""
    from . import _forage

    args = sys.argv[1:] if argv is None else [os.fspath(a) for a in argv]
    # Ctrl-C ends the command at once, as it ends the native binary (Python's
    # own handler would wait for the Rust code to return).
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    sys.stdout.flush()
    sys.stderr.flush()
    status = _forage.cli(["forage", *args], [sys.executable, "-m", "forage"])
    sys.exit(status)


if __name__ == "__main__":
    main()
