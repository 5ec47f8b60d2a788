"""The instance set of section 4, in the public goal-recognition benchmark format.

The world is the bundled scenario ``usar_eval`` (the human in room7, the robot in room1, mk1
in room2, mk2 in room3), with ``medkits`` = M medkits in 1..8: mk1..mk8 lie in room2, room3,
room4, room5, room6, room7, hall5, hall4 and a world of M medkits holds the first M. Every
text is made from usar_eval's files (its problems with their medkit objects and ``(at mkI
L)`` facts rewritten), never from a second copy of the world.

``generate_set(out)`` writes, for every |Ψ| in ``sizes`` and every number of observations
in ``observations``, ``per_cell`` recognition problems (section 4: |Ψ| = 2..11, 1, 3 or 5
observations, 12 each: 360) into folders ``test_{id:03d}_{psi}_{obs}``, id = 1, 2, ... in
that order (|Ψ|, then observations, then the problem of the cell). Each holds domain.pddl,
template.pddl, hyps.dat, obs.dat, real_hyp.dat and resources.yaml
(:mod:`cohab_recognition.benchmark`): Ψ is drawn from the 12 triage goals
``(conducted_triage human L),(not (has_medkit human))``, the real goal from Ψ, θ is the
first observations of one of its optimal plans (``benchmark.generate``). A problem's random
draws come from ``random.Random`` seeded by (seed, id) alone, so a set and any of its
instances regenerate identically. A draw whose real goal's optimal plan is shorter than the
cell's number of observations (possible from M = 6 on: mk6 lies in room7, where the human
starts) is drawn again from the same generator.

``out/robot/`` holds the set's robot side: scenario.yaml, robot.pddl, human.pddl and
domain.pddl, usar_eval with M medkits (for M = 2 the same files, the scenario's domain path
aside), loadable by ``cohab_core.scenario.load_scenario`` and ``plan``.

``generate_scenario_set(out, scenario)`` writes the same kind of set for any scenario with a
robot and a human (a generated building, say): Ψ drawn from that human's hypothesis goal
set (his ``hypotheses`` file, or the planning-graph extension of his believed goal), |Ψ| =
2..|that set| (at most ``len(SIZES) + 1``), θ from his problem, ``robot/`` a copy of the
scenario's files with its one human.

An existing ``out`` must be empty or a previous set: only instance folders and ``robot/``
holding nothing but the files this module writes. Those are deleted and written afresh (so
no folder of a larger earlier set survives); anything else is refused.
"""

from __future__ import annotations

import random
import re
import shutil
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml
from cohab_belief.belief import human_belief
from cohab_core.errors import EvaluationError, clipped
from cohab_core.pddl import Problem, ground_problem, load_domain, load_problem
from cohab_core.scenario import SCENARIO_FILE, Scenario, load_scenario, resolve
from cohab_core.task import Fact, Goal, GroundTask
from cohab_core.textfile import check_path, read_yaml
from cohab_recognition.benchmark import (
    PLACEHOLDER,
    USAR_LOCATIONS,
    Generated,
    OptimalPlans,
    generate,
    triage_goals,
    write_instance,
)

WORLD = 'usar_eval'
"""The bundled scenario of the evaluation world (cohab_scenarios)."""
MEDKIT_LOCATIONS = ('room2', 'room3', 'room4', 'room5', 'room6', 'room7', 'hall5', 'hall4')
"""Where mk1, mk2, ... lie; a world of M medkits holds the first M."""
MAX_MEDKITS = len(MEDKIT_LOCATIONS)
SIZES = range(2, 12)
"""|Ψ| of section 4."""
OBSERVATIONS = (1, 3, 5)
"""Numbers of observations of section 4."""
PER_CELL = 12
"""Problems per (|Ψ|, observations) pair: 10 x 3 x 12 = 360."""
ROBOT = 'robot'
"""The set's robot folder, beside the instances."""
INSTANCE_FILES = frozenset({'domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat',
                            'real_hyp.dat', 'resources.yaml'})
ROBOT_FILES = frozenset({SCENARIO_FILE, 'robot.pddl', 'human.pddl', 'domain.pddl'})
ROBOT_FILE = re.compile(r'[\w.-]+\.(pddl|dat)')
"""Further names in the robot folder of a scenario's set: its PDDL and hypothesis files."""
INSTANCE_NAME = re.compile(r'test_(\d{3,})_(\d+)_(\d+)')
MAX_REDRAWS = 100
"""Draws per problem before a cell's number of observations is declared unreachable."""


@dataclass(frozen=True)
class World:
    """The evaluation world with M medkits: the texts a set is written from, the human's task."""

    medkits: int
    agent: str
    domain_text: str
    human_text: str
    robot_text: str
    template_text: str
    scenario_text: str
    resources_text: str
    task: GroundTask


def instance_name(number: int, psi: int, obs: int) -> str:
    """The folder name of instance ``number`` (from 1)."""
    return f'test_{number:03d}_{psi}_{obs}'


def instance_rng(seed: int, number: int) -> random.Random:
    """The generator of instance ``number`` of the set of ``seed``: (seed, number) alone."""
    return random.Random(f'cohab_eval/{seed}/{number}')


def medkit_names(medkits: int) -> list[str]:
    """mk1..mkM."""
    return [f'mk{i}' for i in range(1, medkits + 1)]


def _check_medkits(medkits: object) -> int:
    if isinstance(medkits, bool) or not isinstance(medkits, int) \
            or not 1 <= medkits <= MAX_MEDKITS:
        raise EvaluationError(f'medkits: expected an integer in 1..{MAX_MEDKITS}, got {medkits!r}')
    return medkits


def with_medkits(text: str, medkits: int, where: str) -> str:
    """A usar_eval problem text with mk1..mkM at MEDKIT_LOCATIONS (objects and init facts)."""
    names = medkit_names(_check_medkits(medkits))
    objects = re.compile(r'^([ \t]*)(?:mk\d+[ \t]+)+- medkit[ \t]*$', re.M)
    if len(objects.findall(text)) != 1:
        raise EvaluationError('expected one line "mk1 mk2 ... - medkit" in :objects', where)
    text = objects.sub(lambda m: m.group(1) + ' '.join(names) + ' - medkit', text)
    placed = re.compile(r'^([ \t]*)\(at mk\d+ \w+\)[ \t]*\n', re.M)
    found = list(placed.finditer(text))
    if not found:
        raise EvaluationError('expected the medkits\' "(at mkI L)" facts in :init', where)
    indent = found[0].group(1)
    facts = ''.join(f'{indent}(at {mk} {loc})\n'
                    for mk, loc in zip(names, MEDKIT_LOCATIONS, strict=False))
    start = found[0].start()
    text = text[:start] + placed.sub('', text[start:])
    return text[:start] + facts + text[start:]


def template_of(problem_text: str, where: str) -> str:
    """A problem text with ``(:goal (and <HYPOTHESIS>))`` as its (one-line) goal."""
    text, count = re.subn(r'\(:goal .*\)\)[ \t]*$', f'(:goal (and {PLACEHOLDER}))',
                          problem_text, flags=re.M)
    if count != 1:
        raise EvaluationError('expected one one-line (:goal ...) to replace', where)
    return text


def _scenario_text(text: str, medkits: int, where: str) -> str:
    """usar_eval's scenario.yaml with domain: domain.pddl and Λ = mk1..mkM."""
    text, count = re.subn(r'^domain:.*$', 'domain: domain.pddl', text, flags=re.M)
    if count != 1:
        raise EvaluationError('expected one top-level "domain:" line', where)
    text, count = re.subn(r'^([ \t]+objects:[ \t]*)\[[^\]\n]*\]', lambda m: m.group(1) + '['
                          + ', '.join(medkit_names(medkits)) + ']', text, flags=re.M)
    if count != 1:
        raise EvaluationError('expected one "objects: [...]" line under resources', where)
    if medkits != 2:
        text = re.sub(r'^name:.*$', f'name: {WORLD}_m{medkits}', text, count=1, flags=re.M)
        placed = ', '.join(f'{mk} in {loc}' for mk, loc in
                           zip(medkit_names(medkits), MEDKIT_LOCATIONS, strict=False))
        text = f'# {WORLD} with {medkits} medkit(s): {placed}.\n' + text
    return text


def resources_text(scenario: Scenario, agent: str, objects: Sequence[str], header: str) -> str:
    """An instance's resources.yaml: ``agent``, Λ = ``objects`` and the scenario's Γ."""
    body = yaml.safe_dump({'agent': agent, 'objects': list(objects),
                           'influences': list(scenario.resources.influences),
                           'in_use': list(scenario.resources.in_use)},
                          default_flow_style=None, sort_keys=False, width=1000)
    return f'# {header}\n' + body


def _check_world(problem: Problem, medkits: int) -> None:
    """The rewritten problem holds exactly mk1..mkM, each at its MEDKIT_LOCATIONS entry."""
    names = medkit_names(medkits)
    declared = sorted(o for o, t in problem.objects.items() if t == 'medkit')
    placed = {f.args[0]: f.args[1] for f in problem.init
              if f.predicate == 'at' and f.args[0] in problem.objects
              and problem.objects[f.args[0]] == 'medkit'}
    expected = dict(zip(names, MEDKIT_LOCATIONS, strict=False))
    if declared != sorted(names) or placed != expected:
        raise EvaluationError(f'medkits {declared} at {placed} after the rewrite, expected '
                         f'{expected}', problem.path)


def load_world(medkits: int = 2) -> World:
    """The evaluation world with M medkits, built from the bundled usar_eval, checked, grounded."""
    _check_medkits(medkits)
    scenario = load_scenario(WORLD)
    if len(scenario.humans) != 1 or scenario.robot is None:
        raise EvaluationError('expected one human and a robot', str(scenario.path))
    human, robot = scenario.humans[0], scenario.robot
    if human.domain != robot.domain:
        raise EvaluationError('expected one domain for the human and the robot',
                              str(scenario.path))
    domain = load_domain(human.domain)
    human_text = with_medkits(human.problem.read_text(), medkits, str(human.problem))
    robot_text = with_medkits(robot.problem.read_text(), medkits, str(robot.problem))
    template = template_of(human_text, str(human.problem))
    human_problem = load_problem(human.problem, domain, human_text)
    for path, text in ((robot.problem, robot_text),
                       (human.problem, template.replace(PLACEHOLDER, ''))):
        _check_world(load_problem(path, domain, text), medkits)
    _check_world(human_problem, medkits)
    return World(medkits, human.agent, human.domain.read_text(), human_text, robot_text,
                 template, _scenario_text(scenario.path.read_text(), medkits,
                                          str(scenario.path)),
                 resources_text(scenario, human.agent, medkit_names(medkits),
                                f'Λ and Γ of the {WORLD} world with {medkits} medkit(s) '
                                '(section 4).'),
                 ground_problem(human_problem))


def write_robot(folder: Path, world: World) -> Path:
    """Write the set's robot scenario (scenario.yaml, robot.pddl, human.pddl, domain.pddl)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in ((SCENARIO_FILE, world.scenario_text), ('robot.pddl', world.robot_text),
                       ('human.pddl', world.human_text), ('domain.pddl', world.domain_text)):
        (folder / name).write_text(text)
    return folder


def draw(world: World | ScenarioWorld, psi: int, obs: int, rng: random.Random,
         candidates: Sequence[Goal], plans: OptimalPlans | None = None) -> Generated:
    """One problem: Ψ of size psi, its real goal, θ of obs actions (redrawn while shorter)."""
    for _ in range(MAX_REDRAWS):
        made = generate(world.task, candidates, psi, obs, rng, plans)
        if len(made.observations) == obs:
            return made
    where = (f'{world.medkits} medkits' if isinstance(world, World)
             else world.scenario.name)
    raise EvaluationError(f'{obs} observation(s): no optimal plan of a real goal was that long in '
                          f'{MAX_REDRAWS} draws (|Ψ| = {psi}, {where})')


def _ours(entry: Path) -> bool:
    """An instance folder or the robot folder, holding only files this module writes."""
    if not entry.is_dir() or entry.is_symlink():
        return False
    if entry.name == ROBOT:
        return all(f.is_file() and (f.name in ROBOT_FILES or ROBOT_FILE.fullmatch(f.name))
                   for f in entry.iterdir())
    if INSTANCE_NAME.fullmatch(entry.name):
        return all(f.is_file() and f.name in INSTANCE_FILES for f in entry.iterdir())
    return False


def prepare(out: Path) -> None:
    """Make ``out`` an empty folder: new, empty, or a previous set (whose folders go)."""
    check_path(out, 'output folder')
    if out.exists() and not out.is_dir():
        raise EvaluationError('not a folder', str(out))
    if out.is_dir():
        entries = sorted(out.iterdir())
        foreign = next((e for e in entries if not _ours(e)), None)
        if foreign is not None:
            raise EvaluationError(f'not empty and not an instance set ({foreign.name!r} is no '
                             f'test_NNN_P_K or {ROBOT} folder of ours): choose another folder',
                             str(out))
        for entry in entries:
            shutil.rmtree(entry)
    out.mkdir(parents=True, exist_ok=True)


def _check_grid(sizes: Sequence[int], observations: Sequence[int], per_cell: int,
                candidates: int = len(USAR_LOCATIONS)) -> None:
    if not sizes or any(not 1 <= s <= candidates for s in sizes):
        raise EvaluationError(f'sizes: expected |Ψ| in 1..{candidates}, got {list(sizes)}')
    if not observations or any(k < 1 for k in observations):
        raise EvaluationError(f'observations: expected numbers >= 1, got {list(observations)}')
    if per_cell < 1:
        raise EvaluationError(f'per_cell: expected >= 1, got {per_cell}')


def _write_cells(out: Path, world: World | ScenarioWorld, candidates: Sequence[Goal],
                 seed: int, sizes: Sequence[int], observations: Sequence[int],
                 per_cell: int) -> list[Path]:
    """The instance folders of every (|Ψ|, observations) cell, ``per_cell`` each, sorted."""
    folders = []
    number = 0
    plans = OptimalPlans(world.task)
    for psi in sizes:
        for obs in observations:
            for _ in range(per_cell):
                number += 1
                made = draw(world, psi, obs, instance_rng(seed, number), candidates, plans)
                folders.append(write_instance(
                    out / instance_name(number, psi, obs), world.domain_text,
                    world.template_text, made.goals, made.observations, made.real,
                    world.resources_text))
    return sorted(folders)


def generate_set(out_dir: Path, seed: int = 0, medkits: int = 2,
                 sizes: Iterable[int] = SIZES, observations: Iterable[int] = OBSERVATIONS,
                 per_cell: int = PER_CELL) -> list[Path]:
    """Write the instance set of section 4 and its robot folder; the instance folders, sorted."""
    out = Path(out_dir)
    sizes, observations = list(sizes), list(observations)
    _check_grid(sizes, observations, per_cell)
    world = load_world(medkits)
    prepare(out)
    write_robot(out / ROBOT, world)
    return _write_cells(out, world, triage_goals(world.agent), seed, sizes, observations,
                        per_cell)


@dataclass(frozen=True)
class ScenarioWorld:
    """A scenario's side of a generated set: its one human's texts, task and Ψ candidates."""

    scenario: Scenario
    agent: str
    domain_text: str
    template_text: str
    resources_text: str
    task: GroundTask
    candidates: tuple[Goal, ...]


def load_scenario_world(name_or_path: str | Path, human: str | None = None) -> ScenarioWorld:
    """The world of a scenario set: ``human`` (default: the first) and his Ψ, grounded."""
    scenario = load_scenario(name_or_path)
    if scenario.robot is None:
        raise EvaluationError('the scenario has no robot', str(scenario.path))
    if not scenario.resources.objects:
        raise EvaluationError('the scenario declares no resources', str(scenario.path))
    specs = {spec.agent: spec for spec in scenario.humans}
    if not specs:
        raise EvaluationError('the scenario has no human', str(scenario.path))
    agent = human if human is not None else scenario.humans[0].agent
    if agent not in specs:
        raise EvaluationError(f'no human {clipped(repr(agent))} in the scenario (humans: '
                              f'{clipped(", ".join(specs))})', str(scenario.path))
    spec = specs[agent]
    if spec.domain != scenario.robot.domain:
        raise EvaluationError('expected one domain for the human and the robot',
                              str(scenario.path))
    domain = load_domain(spec.domain)
    text = spec.problem.read_text()
    problem = load_problem(spec.problem, domain, text)
    goals = tuple(h.goal for h in human_belief(domain, problem, spec).hypotheses)
    if len(goals) < 2:
        raise EvaluationError(f'{agent}\'s hypothesis goal set has {len(goals)} goal(s): a set '
                              'needs 2 or more', str(scenario.path))
    return ScenarioWorld(scenario, agent, spec.domain.read_text(),
                         template_of(text, str(spec.problem)),
                         resources_text(scenario, agent, scenario.resources.objects,
                                        f'Λ and Γ of {scenario.name}, human {agent}.'),
                         ground_problem(problem), goals)


def write_scenario_robot(folder: Path, world: ScenarioWorld) -> Path:
    """Write the set's robot folder: the scenario with its one human, its files beside it."""
    scenario = world.scenario
    data = read_yaml(scenario.path)
    data['humans'] = [h for h in data.get('humans', []) if isinstance(h, dict)
                      and h.get('agent') == world.agent]
    data['description'] = (f'The robot side of an instance set of {scenario.name} '
                           f'(eval generate --scenario), human {world.agent}.')
    files: dict[str, Path] = {}

    def local(path: Path) -> str:
        """The file's name in the robot folder (its own name; one file a name)."""
        name = Path(path).name
        if not ROBOT_FILE.fullmatch(name) or name == SCENARIO_FILE:
            raise EvaluationError(f'{path}: a set copies .pddl and .dat files only',
                                  str(scenario.path))
        if files.setdefault(name, Path(path)).resolve() != Path(path).resolve():
            raise EvaluationError(f'two files named {name} ({files[name]}, {path}): a set '
                                  'copies them into one folder', str(scenario.path))
        return name

    human = next(h for h in scenario.humans if h.agent == world.agent)
    robot = scenario.robot
    assert robot is not None
    data['domain'] = local(human.domain)
    for entry, spec in ((data['humans'][0], human), (data['robot'], robot)):
        entry['problem'] = local(spec.problem)
        if 'domain' in entry:
            entry['domain'] = local(spec.domain)
    hypotheses = data['humans'][0].get('hypotheses')
    if isinstance(hypotheses, dict) and human.hypotheses.file is not None:
        hypotheses['file'] = local(human.hypotheses.file)
    folder.mkdir(parents=True, exist_ok=True)
    for name, path in files.items():
        (folder / name).write_text(path.read_text())
    (folder / SCENARIO_FILE).write_text(yaml.safe_dump(data, sort_keys=False, width=1000,
                                                       allow_unicode=True))
    return folder


def scenario_sizes(world: ScenarioWorld) -> list[int]:
    """|Ψ| of a scenario set: 2..|candidates|, at most as many sizes as section 4's."""
    return list(range(2, min(len(world.candidates), len(SIZES) + 1) + 1))


def generate_scenario_set(out_dir: Path, scenario: str | Path, seed: int = 0,
                          human: str | None = None, sizes: Iterable[int] | None = None,
                          observations: Iterable[int] = OBSERVATIONS,
                          per_cell: int = PER_CELL) -> list[Path]:
    """Write a set of a scenario (section 4's draw, its human's Ψ) and its robot folder."""
    out = Path(out_dir)
    world = load_scenario_world(scenario, human)
    sizes = scenario_sizes(world) if sizes is None else list(sizes)
    observations = list(observations)
    _check_grid(sizes, observations, per_cell, len(world.candidates))
    prepare(out)
    write_scenario_robot(out / ROBOT, world)
    return _write_cells(out, world, world.candidates, seed, sizes, observations, per_cell)


def is_paper_world(scenario: Scenario) -> bool:
    """Whether a robot scenario is usar_eval's (``generate_set``'s, any number of medkits)."""
    return scenario.name == WORLD or re.fullmatch(f'{WORLD}_m\\d+', scenario.name) is not None


def robot_dir(instances_dir: Path) -> Path:
    """The robot scenario folder of a set: its ``robot/``, else the bundled usar_eval's."""
    own = Path(instances_dir) / ROBOT
    if (own / SCENARIO_FILE).is_file():
        return own
    return resolve(WORLD).parent


def instance_cell(folder: Path) -> tuple[int, int, int] | None:
    """(id, |Ψ|, observations) from an instance folder's name, None for another name."""
    match = INSTANCE_NAME.fullmatch(Path(folder).name)
    if match is None:
        return None
    number, psi, obs = (int(g) for g in match.groups())
    return number, psi, obs


def medkit_facts(medkits: int) -> list[Fact]:
    """The ``(at mkI L)`` facts of the world with M medkits."""
    return [Fact('at', (mk, loc)) for mk, loc in
            zip(medkit_names(_check_medkits(medkits)), MEDKIT_LOCATIONS, strict=False)]
