#!/usr/bin/env python3
"""Print a free ROS_DOMAIN_ID, or run a command in one that stays reserved while it runs.

    free_domain_id.py                print a free domain id (1..100) and exit
    free_domain_id.py -- CMD [ARG]   run CMD with ROS_DOMAIN_ID=<free id> and
                                     ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; exit with its code

Ids are coordinated with domain_coordinator (ros-jazzy-domain-coordinator), as launch_testing
does: an id is taken while a TCP port 32768 + id is bound on this machine, so concurrent test
runs and demos that use the same scheme never share a domain. The printed id is only reserved
while this script runs; prefer the `--` form, which keeps it for the lifetime of CMD. Processes
that pick a domain some other way are not seen.
"""

import contextlib
import os
import random
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator

try:
    from domain_coordinator import domain_id
except ImportError:  # same scheme without the package (e.g. before make bootstrap)
    import socket

    PORT_BASE = 32768

    @contextlib.contextmanager
    def domain_id(selector: Callable[[], int] | None = None) -> Iterator[int]:
        """Reserve a domain id like domain_coordinator.domain_id."""
        pick = selector or random_selector()
        for _ in range(100):
            sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            try:
                candidate = pick()
                sock.bind(('', PORT_BASE + candidate))
            except OSError:
                sock.close()
                continue
            try:
                yield candidate
            finally:
                sock.close()
            return
        raise RuntimeError('Failed to get a unique ROS domain ID')


def random_selector() -> Callable[[], int]:
    """Return a selector that walks ids 1..100 from a random start, so callers spread out."""
    start = random.randrange(100)
    count = 0

    def select() -> int:
        nonlocal count
        value = (start + count) % 100 + 1
        count += 1
        return value

    return select


def run(command: list[str]) -> int:
    """Run command in a reserved free domain, localhost-only; return its exit code."""
    with domain_id(random_selector()) as free_id:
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
        with domain_id(random_selector()) as free_id:
            print(free_id)
        return 0
    if argv[0] != '--' or len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    return run(argv[1:])


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
