"""Reading an agent's PDDL files and grounding its problem, shared by the files' contents.

``read_files`` is the one reader of a domain / problem pair: the scenario reader (for the
files' quirks), ``names.load_agent`` and through it every node, tool and episode. What was
read is kept by the files' contents and the strictness they were read with, so the readers
of one process share one Domain, one Problem and one ground task (``AgentFiles.task``); an
edited file is read again. Quirk warnings reach the enclosing ``quirks.reading`` blocks
whether the files were read now or before.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path

from .cache import KeyedCache
from .pddl import Domain, Problem, ground_problem, load_domain, load_problem
from .quirks import default_strict, report_warnings
from .task import GroundTask

FILES_KEPT = 16
"""Domains and problems kept (the newest), each with its ground task once asked for."""


@dataclass(frozen=True, eq=False)
class AgentFiles:
    """An agent's domain and problem as read, and the problem grounded (on first use).

    Compared by identity: one reading of the files is one value.
    """

    domain: Domain
    problem: Problem

    @functools.cached_property
    def task(self) -> GroundTask:
        """The problem grounded as written (all declared objects)."""
        return ground_problem(self.problem)


_DOMAINS: KeyedCache[Domain] = KeyedCache(FILES_KEPT)
_FILES: KeyedCache[AgentFiles] = KeyedCache(FILES_KEPT)


def _contents(path: str | Path) -> tuple[str, bytes] | None:
    """A file's key by contents: its path as given and a digest (None if it cannot be read)."""
    try:
        return str(path), hashlib.blake2b(Path(path).read_bytes(), digest_size=16).digest()
    except OSError:
        return None  # the PDDL reader says what is wrong with it


def read_domain(path: str | Path, strict: bool | None = None) -> Domain:
    """A domain file read and checked (``pddl.load_domain``), shared while its text is the same."""
    strict = default_strict() if strict is None else strict
    key = _contents(path)
    if key is None:
        return load_domain(path, strict)
    domain = _DOMAINS.get_or_make((key, strict), lambda: load_domain(path, strict))
    report_warnings(domain.warnings)
    return domain


def read_files(domain_path: str | Path, problem_path: str | Path,
               strict: bool | None = None) -> AgentFiles:
    """A domain and a problem of it read and checked; BeliefModelError (file:line) if bad."""
    strict = default_strict() if strict is None else strict
    domain = read_domain(domain_path, strict)
    domain_key, problem_key = _contents(domain_path), _contents(problem_path)
    if domain_key is None or problem_key is None:
        return AgentFiles(domain, load_problem(problem_path, domain, strict=strict))
    files = _FILES.get_or_make(
        (domain_key, problem_key, strict),
        lambda: AgentFiles(domain, load_problem(problem_path, domain, strict=strict)))
    report_warnings(files.problem.warnings)
    return files
