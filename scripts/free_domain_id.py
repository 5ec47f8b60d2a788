#!/usr/bin/env python3
"""Print a free ROS_DOMAIN_ID, or run a command in one that stays reserved while it runs.

    free_domain_id.py                print a free domain id (1..100) and exit
    free_domain_id.py -- CMD [ARG]   run CMD with ROS_DOMAIN_ID=<free id> and
                                     ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; exit with its code

Ids are reserved with ``cohab_bringup.harness.free_domain`` (domain_coordinator's scheme, as
launch_testing uses it): an id is taken while a TCP port 32768 + id is bound on this machine,
so concurrent test runs and demos that use the same scheme never share a domain. The printed
id is only reserved while this script runs; prefer the `--` form, which keeps it for the
lifetime of CMD. Processes that pick a domain some other way are not seen. Run it as
``./cohab python scripts/free_domain_id.py``: cohab_bringup must be importable.
"""

import os
import signal
import subprocess
import sys

from cohab_bringup.harness import free_domain


def run(command: list[str]) -> int:
    """Run command in a reserved free domain, localhost-only; return its exit code."""
    with free_domain() as free_id:
        env = dict(os.environ, ROS_DOMAIN_ID=str(free_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        try:
            child = subprocess.Popen(command, env=env)
        except OSError as err:
            print(f'free_domain_id.py: cannot run {command[0]!r}: {err}', file=sys.stderr)
            return 127
        # Ctrl-C reaches the child through the terminal; SIGTERM is passed on.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, lambda signum, frame: child.send_signal(signum))
        code = child.wait()
        return 128 - code if code < 0 else code


def main(argv: list[str]) -> int:
    """Entry point: print an id, or run `-- CMD ...` in one."""
    if not argv:
        with free_domain() as free_id:
            print(free_id)
        return 0
    if argv[0] != '--' or len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    return run(argv[1:])


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
