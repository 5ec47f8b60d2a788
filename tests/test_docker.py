"""Static checks of docker/Dockerfile (no Docker engine runs here)."""

import os
import re
import shlex
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCKERFILE = ROOT / 'docker' / 'Dockerfile'


def instructions() -> list[tuple[str, str]]:
    """Return (INSTRUCTION, arguments) pairs, continuation lines joined, comments dropped."""
    logical, current = [], ''
    for line in DOCKERFILE.read_text().splitlines():
        stripped = line.strip()
        if not current and (not stripped or stripped.startswith('#')):
            continue
        if stripped.startswith('#'):
            continue
        if stripped.endswith('\\'):
            current += stripped[:-1] + ' '
            continue
        logical.append(current + stripped)
        current = ''
    assert not current, 'Dockerfile ends in a line continuation'
    pairs = []
    for text in logical:
        keyword, _, args = text.partition(' ')
        pairs.append((keyword.upper(), args.strip()))
    return pairs


def of(keyword: str) -> list[str]:
    """Return the arguments of every instruction named keyword."""
    return [args for kw, args in instructions() if kw == keyword]


def exec_form(args: str) -> list[str]:
    """Parse a JSON exec-form argument list (["a", "b"]) or a shell-form string."""
    if args.startswith('['):
        return re.findall(r'"((?:[^"\\]|\\.)*)"', args)
    return shlex.split(args)


def copies() -> list[tuple[list[str], str]]:
    """Return (sources, destination) of every COPY from the build context."""
    result = []
    for args in of('COPY'):
        words = [w for w in exec_form(args) if not w.startswith('--')]
        assert not any(w.startswith('--from') for w in exec_form(args))
        result.append((words[:-1], words[-1]))
    return result


def src_packages() -> set[str]:
    """Return the names of the packages in src/ (from their package.xml)."""
    names = set()
    for manifest in ROOT.glob('src/*/package.xml'):
        match = re.search(r'<name>\s*([\w-]+)\s*</name>', manifest.read_text())
        assert match, f'{manifest}: no <name>'
        names.add(match.group(1))
    return names


def test_base_image_is_pinned_to_jazzy() -> None:
    """The first FROM is an official ros image with a jazzy tag (not latest, not rolling)."""
    image = of('FROM')[0].split()[0]
    name, _, tag = image.partition(':')
    assert name == 'ros'
    assert tag.startswith('jazzy'), image


def test_copy_sources_exist() -> None:
    """Every COPY source exists in the repository (the build context is the repo root)."""
    assert copies()
    for sources, _ in copies():
        for source in sources:
            assert (ROOT / source).exists(), f'COPY source {source} missing from the repo'


def test_entrypoint_is_copied_and_executable() -> None:
    """ENTRYPOINT names a file that a COPY puts there from an executable script in the repo."""
    entrypoint = exec_form(of('ENTRYPOINT')[-1])[0]
    sources = [srcs for srcs, dest in copies() if dest == entrypoint]
    assert sources, f'no COPY installs the entrypoint {entrypoint}'
    script = ROOT / sources[0][0]
    assert script.is_file() and os.access(script, os.X_OK), f'{script} is not executable'
    text = script.read_text()
    assert text.startswith('#!')
    assert 'source /opt/ros/jazzy/setup.bash' in text
    assert 'install/setup.bash' in text
    assert 'exec "$@"' in text


def test_builds_exactly_the_packages_in_src() -> None:
    """The colcon build --packages-select lists every package of src/ and no other."""
    builds = [args for args in of('RUN') if 'colcon build' in args]
    assert len(builds) == 1
    words = shlex.split(builds[0].split('colcon build', 1)[1].split('&&')[0])
    selected = words[words.index('--packages-select') + 1:]
    selected = selected[:next((i for i, w in enumerate(selected) if w.startswith('-')),
                              len(selected))]
    assert set(selected) == src_packages()
    assert '--symlink-install' not in words
    assert any(dest.rstrip('/').endswith('/src') for srcs, dest in copies() if 'src/' in srcs)


def test_pip_packages_are_pinned_in_requirements() -> None:
    """Every pip-installed package has a pin in requirements.txt, used as the constraints."""
    pins = {}
    for line in (ROOT / 'requirements.txt').read_text().splitlines():
        name, sep, version = line.partition('==')
        if sep:
            pins[re.sub(r'[-_.]+', '-', name).lower()] = version
    installs = [args for args in of('RUN') if 'pip3 install' in args or 'pip install' in args]
    assert installs
    for args in installs:
        words = shlex.split(args.split('&&')[0])
        assert '--break-system-packages' in words
        constraint = words[words.index('-c') + 1]
        assert any(dest == constraint and srcs == ['requirements.txt']
                   for srcs, dest in copies()), 'constraints file is not requirements.txt'
        names = [w for w in words[words.index(constraint) + 1:] if not w.startswith('-')]
        assert names
        for name in names:
            assert re.sub(r'[-_.]+', '-', name).lower() in pins, f'{name} not pinned'


def test_default_command_launches_the_graph() -> None:
    """CMD runs the bringup launch file."""
    assert exec_form(of('CMD')[-1]) == ['ros2', 'launch', 'cohab_bringup', 'cohab.launch.py']


def test_dockerignore_keeps_outputs_out() -> None:
    """The build context leaves out the venv and the colcon outputs."""
    ignored = (ROOT / '.dockerignore').read_text().split()
    for entry in ('.venv', 'build', 'install', 'log'):
        assert entry in ignored
