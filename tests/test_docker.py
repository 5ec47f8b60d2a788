"""docker/: the Dockerfile and compose.yaml checked statically, their scripts run for real.

No Docker engine runs here. The Dockerfile and compose.yaml are parsed and checked against the
repository (every COPY source exists, every compose command is an executable its package
installs, every package of src/ is built, the mounted parameters files parse and have each
node's section, each node has its enclave and the security environment). The lifecycle manager
the deployment runs (cohab_bringup's installed ``lifecycle_manager``) runs against a real
belief_node in a free ROS domain, and
docker/keystore.sh against a stand-in ``ros2 security`` that lays files out as sros2 does.
"""

from __future__ import annotations

import ast
import os
import re
import shlex
import stat
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCKER = ROOT / 'docker'
DOCKERFILE = DOCKER / 'Dockerfile'
COMPOSE = DOCKER / 'compose.yaml'
MANAGER = '/cohab/install/cohab_bringup/lib/cohab_bringup/lifecycle_manager'
"""The lifecycle manager in the image: the ``bringup`` services and the healthchecks."""
KEYSTORE = DOCKER / 'keystore.sh'
INSTALL = Path(os.environ.get('COHAB_INSTALL', ROOT / 'install'))
IN_IMAGE = Path('/cohab/install')
"""Where the Dockerfile's colcon build puts the install space."""
ENTRYPOINT = '/cohab_entrypoint.sh'
PARAMS = ROOT / 'src/cohab_bringup/config/params.yaml'

PIP_OF_ROSDEP_KEY = {'python3-numpy': 'numpy', 'python3-yaml': 'PyYAML',
                     'python3-matplotlib': 'matplotlib', 'python3-tqdm': 'tqdm',
                     'python3-pytest': 'pytest'}
"""rosdep keys the image takes from pip (pinned by requirements.txt) instead of apt."""

SERVICE_KEYS = {
    'annotations', 'attach', 'blkio_config', 'build', 'cap_add', 'cap_drop', 'cgroup',
    'cgroup_parent', 'command', 'configs', 'container_name', 'cpu_count', 'cpu_percent',
    'credential_spec', 'gpus', 'label_file', 'models', 'post_start', 'pre_stop', 'provider',
    'use_api_socket',
    'cpu_period', 'cpu_quota', 'cpu_rt_period', 'cpu_rt_runtime', 'cpu_shares', 'cpus',
    'cpuset', 'depends_on', 'deploy', 'develop', 'device_cgroup_rules', 'devices', 'dns',
    'dns_opt', 'dns_search', 'domainname', 'entrypoint', 'env_file', 'environment', 'expose',
    'extends', 'external_links', 'extra_hosts', 'group_add', 'healthcheck', 'hostname',
    'image', 'init', 'ipc', 'isolation', 'labels', 'links', 'logging', 'mac_address',
    'mem_limit', 'mem_reservation', 'mem_swappiness', 'memswap_limit', 'network_mode',
    'networks', 'oom_kill_disable', 'oom_score_adj', 'pid', 'pids_limit', 'platform',
    'ports', 'privileged', 'profiles', 'pull_policy', 'read_only', 'restart', 'runtime',
    'scale', 'secrets', 'security_opt', 'shm_size', 'stdin_open', 'stop_grace_period',
    'stop_signal', 'storage_opt', 'sysctls', 'tmpfs', 'tty', 'ulimits', 'user', 'userns_mode',
    'uts', 'volumes', 'volumes_from', 'working_dir'}
"""The service keys of the Compose Specification (a typo would be ignored by no engine)."""


# -- the Dockerfile -----------------------------------------------------------------------------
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


def global_args() -> dict[str, str]:
    """The ARGs before the first FROM, with their defaults (quotes removed)."""
    found = {}
    for keyword, args in instructions():
        if keyword == 'FROM':
            break
        if keyword == 'ARG':
            name, _, value = args.partition('=')
            found[name] = shlex.split(value)[0] if value else ''
    return found


def stages() -> list[dict]:
    """Every stage: name, base (ARGs expanded), its instructions."""
    args = global_args()
    result = []
    for keyword, text in instructions():
        if keyword == 'FROM':
            words = text.split()
            base = re.sub(r'\$\{(\w+)\}', lambda m: args[m.group(1)], words[0])
            name = words[2] if len(words) == 3 and words[1].upper() == 'AS' else ''
            result.append({'name': name, 'base': base, 'instructions': []})
        elif result:
            result[-1]['instructions'].append((keyword, text))
    return result


def final_stage() -> dict:
    """The stage ``docker build`` without --target builds: the last one."""
    return stages()[-1]


def of(keyword: str, stage: dict | None = None) -> list[str]:
    """The arguments of every instruction named keyword (in one stage, or in all)."""
    pairs = stage['instructions'] if stage else instructions()
    return [args for kw, args in pairs if kw == keyword]


def exec_form(args: str) -> list[str]:
    """Parse a JSON exec-form argument list (["a", "b"]) or a shell-form string."""
    if args.startswith('['):
        return re.findall(r'"((?:[^"\\]|\\.)*)"', args)
    return shlex.split(args)


def copies(stage: dict | None = None) -> list[tuple[list[str], str]]:
    """Return (sources, destination) of every COPY from the build context (not --from)."""
    result = []
    for args in of('COPY', stage):
        words = exec_form(args)
        if any(w.startswith('--from') for w in words):
            continue
        words = [w for w in words if not w.startswith('--')]
        result.append((words[:-1], words[-1]))
    return result


def copied_to(path: str) -> Path | None:
    """The repository file the final stage COPYs to ``path`` (a file or into a folder)."""
    for sources, dest in copies(final_stage()):
        for source in sources:
            if dest == path or (dest.endswith('/') and dest + Path(source).name == path):
                return ROOT / source
    return None


def src_packages() -> dict[str, Path]:
    """Package name -> folder of every package in src/ (from its package.xml)."""
    names = {}
    for manifest in ROOT.glob('src/*/package.xml'):
        match = re.search(r'<name>\s*([\w-]+)\s*</name>', manifest.read_text())
        assert match, f'{manifest}: no <name>'
        names[match.group(1)] = manifest.parent
    return names


def console_scripts(package: str) -> dict[str, str]:
    """Executable -> 'module:function' of a package's setup.py console_scripts."""
    setup = src_packages()[package] / 'setup.py'
    if not setup.is_file():
        return {}
    for node in ast.walk(ast.parse(setup.read_text())):
        if isinstance(node, ast.keyword) and node.arg == 'entry_points':
            entries = ast.literal_eval(node.value).get('console_scripts', [])
            return dict((s.strip() for s in e.split('=', 1)) for e in entries)
    return {}


def rosdep_keys(tags: tuple[str, ...]) -> set[str]:
    """The keys of the package.xml files' dependencies of the given tags."""
    keys = set()
    for folder in src_packages().values():
        for element in ET.parse(folder / 'package.xml').getroot():
            if element.tag in tags:
                keys.add(element.text.strip())
    return keys - set(src_packages())


def test_multi_stage_with_a_small_final_stage() -> None:
    """A build stage with colcon, and a final stage that only copies its results."""
    names = [s['name'] for s in stages()]
    assert len(names) >= 2 and 'build' in names
    final = final_stage()
    assert final['name'] not in ('build', 'test')
    assert not any('colcon build' in args for args in of('RUN', final))
    assert not any(srcs == ['src/'] for srcs, _ in copies(final)), 'sources in the final image'
    assert not any(re.search(r'\b(build-essential|g\+\+|gcc|python3-pip|python3-dev)\b', args)
                   for args in of('RUN', final))
    from_build = [exec_form(a) for a in of('COPY', final) if '--from=build' in a]
    assert [str(IN_IMAGE)] * 2 in [w[1:] for w in from_build], 'install space not copied'
    assert any('/usr/local/lib/python3' in w[1] for w in from_build), 'pip packages not copied'
    assert final['base'].startswith('ros:jazzy-ros-core'), 'final stage not on ros-core'


def test_base_images_are_jazzy_pinned_by_digest() -> None:
    """Every stage stands on an official jazzy image by tag and sha256 digest, or on a stage."""
    names = {s['name'] for s in stages()}
    for stage in stages():
        if stage['base'] in names:
            continue
        match = re.fullmatch(r'ros:(jazzy-[\w.-]+)@sha256:([0-9a-f]{64})', stage['base'])
        assert match, f'stage {stage["name"]}: {stage["base"]} is not ros:jazzy-...@sha256:...'


def test_ros_packages_come_from_a_pinned_snapshot() -> None:
    """Every apt-get install comes after the switch to the dated ROS snapshot."""
    args = global_args()
    assert re.fullmatch(r'\d{4}-\d{2}-\d{2}', args['ROS_SNAPSHOT'])
    assert re.fullmatch(r'[0-9A-F]{40}', args['ROS_SNAPSHOT_KEY'])
    script = copied_to('/usr/local/sbin/cohab-ros-snapshot')
    assert script is not None and os.access(script, os.X_OK)
    text = script.read_text()
    assert 'snapshots.ros.org/jazzy/$date/ubuntu' in text
    assert 'packages\\.ros\\.org' in text, 'the live repository is not checked for'
    switched: set[str] = set()
    switch = 'cohab-ros-snapshot "$ROS_SNAPSHOT" "$ROS_SNAPSHOT_KEY"'
    for stage in stages():
        on = stage['base'] in switched
        for keyword, text in stage['instructions']:
            if keyword == 'RUN' and switch in text:
                on = True
            if keyword == 'RUN' and 'apt-get install' in text:
                assert on, f'stage {stage["name"]}: apt-get install before the ROS snapshot'
        if on:
            switched.add(stage['name'])


def test_final_user_is_not_root() -> None:
    """The final stage ends as the unprivileged user it creates."""
    final = final_stage()
    user = of('USER', final)[-1]
    uid, _, gid = user.partition(':')
    assert uid not in ('root', '0') and gid not in ('root', '0')
    creates = ' '.join(of('RUN', final))
    assert f'--uid {uid}' in creates and f'--gid {gid or uid}' in creates
    keyword_order = [kw for kw, _ in final['instructions']]
    last_user = len(keyword_order) - 1 - keyword_order[::-1].index('USER')
    assert 'RUN' not in keyword_order[last_user:], 'a RUN after the last USER'


def test_copy_sources_exist() -> None:
    """Every COPY source exists in the repository (the build context is the repo root)."""
    assert copies()
    for sources, _ in copies():
        for source in sources:
            assert (ROOT / source).exists(), f'COPY source {source} missing from the repo'


def test_copied_scripts_are_executable() -> None:
    """Every script the image gets from docker/ has a shebang and its executable bit."""
    for sources, _ in copies():
        for source in sources:
            path = ROOT / source
            if path.suffix in ('.sh', '.py'):
                assert os.access(path, os.X_OK), f'{source} is not executable'
                assert path.read_text().startswith('#!'), f'{source}: no shebang'


def test_entrypoint_is_copied_and_executable() -> None:
    """ENTRYPOINT names a file that a COPY puts there from an executable script in the repo."""
    entrypoint = exec_form(of('ENTRYPOINT', final_stage())[-1])[0]
    assert entrypoint == ENTRYPOINT
    script = copied_to(entrypoint)
    assert script is not None, f'no COPY installs the entrypoint {entrypoint}'
    assert script.is_file() and os.access(script, os.X_OK), f'{script} is not executable'
    text = script.read_text()
    assert text.startswith('#!')
    assert 'source /opt/ros/jazzy/setup.bash' in text
    assert f'source {IN_IMAGE}/setup.bash' in text
    assert 'exec "$@"' in text


def test_builds_exactly_the_packages_in_src() -> None:
    """The colcon build --packages-select lists every package of src/ and no other."""
    builds = [args for args in of('RUN') if 'colcon build' in args]
    assert len(builds) == 1
    words = shlex.split(builds[0].split('colcon build', 1)[1].split('&&')[0])
    selected = words[words.index('--packages-select') + 1:]
    selected = selected[:next((i for i, w in enumerate(selected) if w.startswith('-')),
                              len(selected))]
    assert set(selected) == set(src_packages())
    assert '--symlink-install' not in words
    assert any(dest.rstrip('/') == '/cohab/src' for srcs, dest in copies() if srcs == ['src/'])


def test_rosdep_installs_from_the_package_xml_files() -> None:
    """Build dependencies installed by rosdep, exec dependencies resolved for the final stage.

    The keys rosdep skips are all taken from pip.
    """
    build = next(s for s in stages() if s['name'] == 'build')
    runs = of('RUN', build)
    install = next(r for r in runs if 'rosdep install' in r)
    assert '--from-paths src --ignore-src' in install
    for kind in ('build', 'buildtool', 'build_export'):
        assert f'--dependency-types {kind} ' in install
    keys = next(r for r in runs if 'rosdep keys' in r)
    assert '--from-paths src --ignore-src --dependency-types exec' in keys
    assert '> /cohab/runtime-apt.txt' in keys
    final = final_stage()
    assert any('/cohab/runtime-apt.txt' in a for a in of('COPY', final) if '--from=build' in a)
    assert any('xargs -a /tmp/cohab-runtime-apt.txt apt-get install' in r
               and 'ros-jazzy-sros2' in r for r in of('RUN', final))
    skipped = set(global_args()['ROSDEP_SKIP_KEYS'].split())
    assert skipped <= rosdep_keys(('exec_depend', 'depend', 'test_depend')), 'stale skip key'
    pip_installed = {name for stage in stages() for name in pip_installs(stage)}
    for key in skipped:
        assert PIP_OF_ROSDEP_KEY[key] in pip_installed, f'{key} skipped but not pip-installed'
    for key in rosdep_keys(('exec_depend', 'depend')) & set(PIP_OF_ROSDEP_KEY):
        if PIP_OF_ROSDEP_KEY[key] in pip_installed:
            assert key in skipped, f'{key} would come from apt beside pip'


def pip_installs(stage: dict) -> list[str]:
    """The packages named by the stage's ``pip3 install`` commands."""
    names = []
    for args in of('RUN', stage):
        for command in args.split('&&'):
            words = shlex.split(command)
            if words[:2] == ['pip3', 'install']:
                constraint = words[words.index('-c') + 1]
                names += [w for w in words[words.index(constraint) + 1:] if not w.startswith('-')]
    return names


def test_pip_packages_are_pinned_in_requirements() -> None:
    """Every pip-installed package has a pin in requirements.txt, used as the constraints."""
    pins = {}
    for line in (ROOT / 'requirements.txt').read_text().splitlines():
        name, sep, version = line.partition('==')
        if sep:
            pins[re.sub(r'[-_.]+', '-', name).lower()] = version
    commands = [c for args in of('RUN') for c in args.split('&&') if 'pip3 install' in c]
    assert commands
    for command in commands:
        words = shlex.split(command)
        assert '--break-system-packages' in words
        constraint = words[words.index('-c') + 1]
        assert constraint == '/cohab/requirements.txt'
    assert ['requirements.txt'] in [srcs for srcs, dest in copies() if dest == constraint]
    names = [n for stage in stages() for n in pip_installs(stage)]
    assert names
    for name in names:
        assert re.sub(r'[-_.]+', '-', name).lower() in pins, f'{name} not pinned'


def test_default_command_launches_the_graph() -> None:
    """CMD runs the bringup launch file, stopped by SIGINT."""
    final = final_stage()
    assert exec_form(of('CMD', final)[-1]) == ['ros2', 'launch', 'cohab_bringup',
                                               'cohab.launch.py']
    assert of('STOPSIGNAL', final) == ['SIGINT']


def test_image_keeps_localhost_discovery() -> None:
    """Outside the compose deployment the image discovers on localhost only."""
    env = ' '.join(of('ENV', final_stage()))
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in env
    assert 'ROS_SECURITY' not in env


def test_dockerignore_keeps_outputs_out() -> None:
    """The build context leaves out the venv and the colcon outputs."""
    ignored = (ROOT / '.dockerignore').read_text().split()
    for entry in ('.venv', 'build', 'install', 'log'):
        assert entry in ignored


# -- compose.yaml -------------------------------------------------------------------------------
def compose() -> dict:
    """compose.yaml as YAML (anchors and merge keys resolved)."""
    return yaml.safe_load(COMPOSE.read_text())


def services() -> dict[str, dict]:
    """The compose services."""
    return compose()['services']


def node_executables() -> dict[str, str]:
    """Lifecycle node executable -> package: ``*_node`` scripts, cohab_sim's, plan_executive.

    ``pose_server`` is an example server for a robot, not a node of the deployed graph.
    """
    found = {}
    for package in src_packages():
        for name in console_scripts(package):
            if name.endswith('_node') or package == 'cohab_sim' or name == 'plan_executive':
                found[name] = package
    return found


def node_services() -> dict[str, dict]:
    """The services that run a lifecycle node (service name = node name = executable)."""
    return {name: s for name, s in services().items() if name in node_executables()}


def ros_services() -> dict[str, dict]:
    """The services that join the ROS graph (all but the keystore)."""
    return {name: s for name, s in services().items() if name != 'keystore'}


def volume_mounts(service: dict) -> list[tuple[str, str, str]]:
    """(source, target, mode) of every short-syntax volume."""
    result = []
    for volume in service.get('volumes', []):
        source, target, *mode = volume.split(':')
        result.append((source, target, mode[0] if mode else 'rw'))
    return result


def test_compose_parses_with_the_expected_keys() -> None:
    """Top-level and service keys are the Compose Specification's; every service has an image."""
    doc = compose()
    assert set(doc) - {'name', 'services', 'networks', 'volumes'} <= {
        k for k in doc if k.startswith('x-')}
    assert doc['name'] == 'cohab'
    images = set()
    for name, service in services().items():
        unknown = set(service) - SERVICE_KEYS
        assert not unknown, f'{name}: unknown keys {unknown}'
        assert service['build'] == {'context': '..', 'dockerfile': 'docker/Dockerfile'}
        images.add(service['image'])
    assert len(images) == 1, 'one image for all services'
    assert (COMPOSE.parent / '..' / 'docker' / 'Dockerfile').resolve() == DOCKERFILE


def test_one_service_per_node() -> None:
    """Every lifecycle node executable has a service of its name; viz and the sim included."""
    assert set(node_services()) == set(node_executables())
    assert {'belief_node', 'recognition_node', 'planner_node', 'world_node', 'plan_executive',
            'human_sim'} <= set(node_services())


def command_of(service: dict) -> list[str]:
    """The argv the container runs after the entrypoint (entrypoint words included if set)."""
    return [*service.get('entrypoint', [])[1:], *service.get('command', [])]


def check_in_image(path: str) -> None:
    """``path`` is something the image has: an installed executable or data file, or a COPY."""
    if path.startswith(f'{IN_IMAGE}/'):
        parts = Path(path).relative_to(IN_IMAGE).parts
        package = parts[0]
        assert package in src_packages(), f'{path}: {package} is not a package of src/'
        if parts[1] == 'lib':
            assert parts[2] == package and len(parts) == 4, path
            assert parts[3] in console_scripts(package), \
                f'{path}: not a console script of {package}/setup.py'
        else:
            assert parts[1:3] == ('share', package), path
            assert (src_packages()[package] / Path(*parts[3:])).exists(), \
                f'{path}: not in src/{package}'
        if (INSTALL / package).is_dir():
            local = INSTALL / Path(*parts)
            assert local.exists(), f'{path}: {local} not installed'
            if parts[1] == 'lib':
                assert os.access(local, os.X_OK), f'{local} is not executable'
    else:
        source = copied_to(path) or copied_to(f'/usr/local/bin/{path}')
        assert source is not None, f'{path}: nothing in the image (no COPY puts it there)'


def test_every_command_is_installed() -> None:
    """Each command is an executable its package installs (setup.py and the install tree)."""
    for name, service in services().items():
        argv = command_of(service)
        assert argv, f'{name}: no command'
        check_in_image(argv[0])
        for arg in argv[1:]:
            if arg.startswith(f'{IN_IMAGE}/'):
                check_in_image(arg)
        if name in node_executables():
            package = node_executables()[name]
            assert argv[0] == f'{IN_IMAGE}/{package}/lib/{package}/{name}'
            assert argv[1] == '--ros-args'
        if service.get('entrypoint'):
            assert service['entrypoint'][0] == ENTRYPOINT


def params_files(service: dict) -> list[tuple[Path, str, str]]:
    """(file in the repo, path in the container, mode) of the params files a service mounts."""
    return [((COMPOSE.parent / source).resolve(), target, mode)
            for source, target, mode in volume_mounts(service) if target.endswith('.yaml')]


def test_params_files_are_mounted_read_only_and_parse() -> None:
    """Each node mounts its params files read-only, passes them, and has a section in one."""
    for name, service in node_services().items():
        files = params_files(service)
        assert files, f'{name}: no params file mounted'
        argv = command_of(service)
        sections: set[str] = set()
        for host, target, mode in files:
            assert mode == 'ro', f'{name}: {target} not read-only'
            assert host.is_file(), f'{name}: {host} missing'
            doc = yaml.safe_load(host.read_text())
            assert isinstance(doc, dict)
            for key, value in doc.items():
                assert set(value) == {'ros__parameters'}, f'{host}: {key}'
                assert isinstance(value['ros__parameters'], dict), f'{host}: {key}'
            sections |= set(doc)
            at = argv.index(target)
            assert argv[at - 1] == '--params-file', f'{name}: {target} mounted but not passed'
        assert f'/**/{name}' in sections or f'/{name}' in sections, \
            f'{name}: no section in {[str(f[0]) for f in files]}'
    assert all(PARAMS in [f[0] for f in params_files(s)] for s in node_services().values())


def test_long_running_services_restart_on_failure() -> None:
    """Nodes and managers restart on failure; the one-shot jobs are bounded."""
    for name, service in services().items():
        if name == 'keystore':
            assert service['restart'] == 'no'
        elif name == 'replay':
            assert re.fullmatch(r'on-failure:\d', service['restart'])
        else:
            assert service['restart'] == 'on-failure', name


def test_healthchecks_are_the_lifecycle_state() -> None:
    """Each node is healthy while ``lifecycle_manager check /NODE`` finds it active."""
    check_in_image(MANAGER)
    for name, service in node_services().items():
        check = service['healthcheck']
        assert check['test'] == ['CMD', ENTRYPOINT, MANAGER, 'check', f'/{name}']
        assert {'interval', 'timeout', 'start_period', 'retries'} <= set(check)
    assert not (DOCKER / 'cohab_lifecycle.py').exists(), 'a second lifecycle manager'


def bringup_nodes(service: str) -> list[str]:
    """The nodes a ``lifecycle_manager bringup`` service manages, in order."""
    argv = command_of(services()[service])
    assert argv[:2] == [MANAGER, 'bringup']
    return [a for a in argv[2:] if a.startswith('/')]


def test_every_node_is_managed_in_data_flow_order() -> None:
    """The graph comes up as with ./cohab graph, the episode's nodes after it, world last."""
    from cohab_bringup.graph import NODES, VIZ

    graph = [f'/{name}' for name, _ in NODES] + [f'/{VIZ.name}']
    assert bringup_nodes('bringup') == graph
    episode = bringup_nodes('sim_bringup')
    assert episode[-1] == '/world_node'
    assert sorted(graph + episode) == sorted(f'/{n}' for n in node_services())
    sim = services()['sim_bringup']
    for name in ('belief_node', 'recognition_node', 'planner_node'):
        assert sim['depends_on'][name] == {'condition': 'service_healthy'}
    for name in episode:
        assert services()[name[1:]]['profiles'] == sim['profiles'] == ['sim']


def test_replay_plays_the_bundled_bag_once_the_graph_is_active() -> None:
    """The replay service runs cohab_bringup's replay on the installed USAR bag."""
    replay = services()['replay']
    argv = command_of(replay)
    assert argv[0] == f'{IN_IMAGE}/cohab_bringup/lib/cohab_bringup/replay'
    bag = Path(argv[1])
    assert bag == IN_IMAGE / 'cohab_bringup/share/cohab_bringup/bags/usar_observations'
    assert (ROOT / 'src/cohab_bringup/bags' / bag.name / 'metadata.yaml').is_file()
    for name in ('belief_node', 'recognition_node', 'planner_node'):
        assert replay['depends_on'][name] == {'condition': 'service_healthy'}
    assert replay['profiles'] == ['replay']


def keystore_env() -> dict[str, str]:
    """The keystore service's environment."""
    return services()['keystore']['environment']


def test_every_ros_service_is_secured_with_its_own_enclave() -> None:
    """SROS2 enforced everywhere, one enclave per service, all made by the keystore service."""
    enclaves = keystore_env()['COHAB_ENCLAVES'].split()
    assert len(enclaves) == len(set(enclaves))
    seen = []
    for name, service in ros_services().items():
        env = service['environment']
        assert env['ROS_SECURITY_ENABLE'] == 'true', name
        assert env['ROS_SECURITY_STRATEGY'] == 'Enforce', name
        keystore = env['ROS_SECURITY_KEYSTORE']
        assert ('keystore', keystore, 'ro') in volume_mounts(service), name
        assert env['ROS_SECURITY_ENCLAVE_OVERRIDE'] == f'/cohab/{name}'
        seen.append(env['ROS_SECURITY_ENCLAVE_OVERRIDE'])
        assert service['depends_on']['keystore'] == {
            'condition': 'service_completed_successfully'}
        assert 'keystore_ca' not in [s for s, _, _ in volume_mounts(service)], \
            f'{name} mounts the CA'
    assert sorted(seen) == sorted(enclaves), 'an enclave without a service, or the reverse'


def test_one_domain_on_a_private_network() -> None:
    """One ROS_DOMAIN_ID (the keystore's too), SUBNET discovery on an internal network, UDP."""
    assert compose()['networks']['dds'] == {'internal': True}
    domains = {s['environment']['ROS_DOMAIN_ID'] for s in services().values()}
    assert len(domains) == 1 and re.fullmatch(r'\$\{ROS_DOMAIN_ID:-\d+\}', domains.pop())
    for name, service in ros_services().items():
        assert service['networks'] == ['dds'], name
        assert service['environment']['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
        assert service['environment']['FASTDDS_BUILTIN_TRANSPORTS'] == 'UDPv4'
    keystore = services()['keystore']
    assert keystore['network_mode'] == 'none'
    assert keystore['entrypoint'] == [ENTRYPOINT, '/cohab/docker/keystore.sh']
    assert copied_to('/cohab/docker/keystore.sh') == KEYSTORE
    assert copied_to('/cohab/docker/governance.xml') == DOCKER / 'governance.xml'
    mounts = volume_mounts(keystore)
    assert ('keystore', keystore_env()['ROS_SECURITY_KEYSTORE'], 'rw') in mounts
    assert ('keystore_ca', keystore_env()['COHAB_KEYSTORE_CA'], 'rw') in mounts
    assert set(compose()['volumes']) == {'keystore', 'keystore_ca'}


def test_containers_run_without_privileges() -> None:
    """Read-only root, no capabilities, no new privileges, no host namespaces, an init."""
    for name, service in services().items():
        assert service['read_only'] is True and service['init'] is True, name
        assert service['cap_drop'] == ['ALL'], name
        assert 'no-new-privileges:true' in service['security_opt'], name
        assert not service.get('privileged') and 'user' not in service, name
        assert service.get('network_mode', 'none') == 'none', name
        assert service['tmpfs'] == ['/tmp'], name


def test_governance_encrypts_everything() -> None:
    """docker/governance.xml: authenticated participants only, every protection kind ENCRYPT."""
    text = (DOCKER / 'governance.xml').read_text()
    rule = ET.fromstring(text).find('domain_access_rules/domain_rule')
    assert rule.findtext('domains/id') == '@ROS_DOMAIN_ID@'
    assert rule.findtext('allow_unauthenticated_participants') == 'false'
    assert rule.findtext('enable_join_access_control') == 'true'
    kinds = [e for e in rule.iter() if e.tag.endswith('_protection_kind')]
    assert len(kinds) == 5 and {e.text for e in kinds} == {'ENCRYPT'}
    topic = rule.find('topic_access_rules/topic_rule')
    assert topic.findtext('topic_expression') == '*'
    for flag in ('discovery', 'liveliness', 'read_access_control', 'write_access_control'):
        key = f'enable_{flag}' if 'access' in flag else f'enable_{flag}_protection'
        assert topic.findtext(key) == 'true', key
    assert '@ROS_DOMAIN_ID@' in KEYSTORE.read_text()


# -- lifecycle_manager against a real node ------------------------------------------------------
def installed_manager() -> str:
    """The lifecycle_manager of the local install space (what the image's colcon build makes)."""
    from cohab_bringup.lifecycle_manager import executable

    return str(executable('cohab_bringup', 'lifecycle_manager'))


def lifecycle_proc(domain: int, *args: str):
    """The installed lifecycle_manager as a process in ``domain``."""
    from cohab_bringup.harness import Proc, ros_env

    return Proc('lifecycle_manager', [installed_manager(), *args], ros_env(domain))


def lifecycle_run(domain: int, *args: str, timeout: float = 60.0) -> tuple[int, str]:
    """Run lifecycle_manager to its end: (exit status, output)."""
    proc = lifecycle_proc(domain, *args)
    try:
        return proc.wait(timeout), proc.output
    finally:
        proc.stop()


@pytest.mark.ros
def test_lifecycle_manager_keeps_a_node_active_across_a_crash() -> None:
    """In order, never past a missing node; a crashed node's successor is brought back up."""
    from cohab_bringup.harness import free_domain, spawn

    def belief():
        return spawn('belief_node', 'belief_node', '--ros-args', '--params-file', str(PARAMS),
                     domain=domain)

    def check() -> tuple[int, str]:
        code, out = lifecycle_run(domain, 'check', '/belief_node', '--timeout', '30')
        return code, out.strip()

    with free_domain() as domain:
        node = belief()
        try:
            assert check() == (1, 'lifecycle_manager: /belief_node: unconfigured, not active')
            code, out = lifecycle_run(domain, 'bringup', '/missing_node', '/belief_node',
                                      '--once', '--wait', '5', '--period', '0.2')
            assert code == 1 and '/belief_node:' not in out
            assert check() == (1, 'lifecycle_manager: /belief_node: unconfigured, not active')
            code, out = lifecycle_run(domain, 'bringup', '/belief_node', '/missing_node',
                                      '--once', '--wait', '5', '--period', '0.2')
            assert code == 1
            assert 'lifecycle_manager: /belief_node: configured\n' \
                   'lifecycle_manager: /belief_node: activated' in out
            assert check() == (0, '/belief_node: active')

            manager = lifecycle_proc(domain, 'bringup', '/belief_node', '--period', '0.2')
            try:
                manager.wait_for_line(r'all 1 nodes active: /belief_node$', 60)
                assert 'configured' not in manager.output, 'an active node was reconfigured'
                node.kill()
                node = belief()
                mark = len(manager.lines)
                manager.wait_for_line(r'/belief_node: configured$', 90, start=mark)
                manager.wait_for_line(r'all 1 nodes active: /belief_node$', 90, start=mark)
                assert check() == (0, '/belief_node: active')
            finally:
                code = manager.stop()  # SIGINT: compose.yaml's stop_signal
            assert code == 0
            assert manager.lines[-1] == \
                'lifecycle_manager: SIGINT: stopping (the nodes stay as they are)'
            assert check() == (0, '/belief_node: active')
        finally:
            node.stop()


@pytest.mark.ros
def test_lifecycle_once_gives_up_on_a_missing_node() -> None:
    """With --once, bringup exits 1 after --wait when a node never comes up; check exits 1."""
    from cohab_bringup.harness import free_domain

    with free_domain() as domain:
        code, out = lifecycle_run(domain, 'bringup', '/missing_node', '--once', '--wait', '1')
        assert code == 1
        assert out.splitlines()[-1] == 'lifecycle_manager: not every node active after 1 s'
        code, out = lifecycle_run(domain, 'check', '/missing_node', '--timeout', '1')
        assert (code, out.strip()) == (
            1, 'lifecycle_manager: /missing_node: no lifecycle services after 1 s')


@pytest.mark.parametrize('args, message', [
    (['bringup'], 'the following arguments are required: NODE'),
    (['bringup', '/a', 'a'], '/a named twice'),
    (['bringup', '/a b'], "'/a b' is not a node name"),
    (['bringup', '/a', '--period', '0'], '0 is not in (0, 3600] s'),
    (['bringup', '/a', '--wait', 'inf'], 'inf is not in (0, 86400] s'),
    (['bringup', '/a', '--name', 'x-y'], "--name 'x-y': not a node name"),
    (['bringup', *(f'/n{i}' for i in range(101))], '101 nodes: at most 100'),
    (['check', '/a', '--timeout', '-1'], '-1 is not in (0, 600] s'),
    (['status'], "invalid choice: 'status'"),
])
def test_lifecycle_usage_errors(args: list[str], message: str) -> None:
    """Bad usage: exit 2, the reason on the last line, no traceback, no ROS started."""
    result = subprocess.run([installed_manager(), *args], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2
    assert message in result.stderr.splitlines()[-1]
    assert 'Traceback' not in result.stderr


# -- keystore.sh against a stand-in ros2 security -----------------------------------------------
FAKE_ROS2 = r'''#!/bin/bash
# Stand-in for `ros2 security create_keystore|create_enclave`, laying files out as sros2 does.
set -euo pipefail
[[ $1 == security ]] || exit 3
root=$3
case $2 in
  create_keystore)
    [[ ! -f $root/enclaves/governance.p7s ]] || { echo 'keystore exists' >&2; exit 1; }
    mkdir -p "$root/public" "$root/private" "$root/enclaves"
    echo "CA CERT $RANDOM$RANDOM$RANDOM" > "$root/public/ca.cert.pem"
    echo 'CA PRIVATE KEY' > "$root/private/ca.key.pem"
    for ca in identity_ca permissions_ca; do
      ln -sf ca.cert.pem "$root/public/$ca.cert.pem"
      ln -sf ca.key.pem "$root/private/$ca.key.pem"
    done
    [[ -f $root/enclaves/governance.xml ]] \
      || printf '<dds><id>%s</id><rtps_protection_kind>SIGN</rtps_protection_kind></dds>\n' \
        "${ROS_DOMAIN_ID:-0}" > "$root/enclaves/governance.xml"
    { echo SIGNED; cat "$root/enclaves/governance.xml"; } > "$root/enclaves/governance.p7s" ;;
  create_enclave)
    dir=$root/enclaves$4
    mkdir -p "$dir"
    up=$(realpath --relative-to="$dir" "$root")
    ln -sf "$up/public/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
    ln -sf "$up/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
    ln -sf "$up/enclaves/governance.p7s" "$dir/governance.p7s"
    if [[ ! -f $dir/cert.pem ]]; then
      echo "CERT $4 $RANDOM$RANDOM$RANDOM" > "$dir/cert.pem"
      echo "PRIVATE KEY $4" > "$dir/key.pem"
    fi
    printf '<permissions><id>%s</id></permissions>\n' "${ROS_DOMAIN_ID:-0}" \
      > "$dir/permissions.xml"
    { echo SIGNED; cat "$dir/permissions.xml"; } > "$dir/permissions.p7s" ;;
  *) exit 3 ;;
esac
'''


@pytest.fixture
def keystore_run(tmp_path: Path):
    """Run docker/keystore.sh with the stand-in ros2: (exit status, stdout, stderr)."""
    bin_dir = tmp_path / 'bin'
    bin_dir.mkdir()
    fake = bin_dir / 'ros2'
    fake.write_text(FAKE_ROS2)
    fake.chmod(0o755)

    def run(*args: str, **env: str) -> subprocess.CompletedProcess:
        full = {'PATH': f'{bin_dir}:{os.environ["PATH"]}', 'ROS_DOMAIN_ID': '42',
                'COHAB_ENCLAVES': '/cohab/belief_node /cohab/planner_node',
                'COHAB_KEYSTORE_CA': str(tmp_path / 'ca'),
                'ROS_SECURITY_KEYSTORE': str(tmp_path / 'keystore'), **env}
        return subprocess.run(['bash', str(KEYSTORE), *args], env=full, capture_output=True,
                              text=True, timeout=60)

    return run, tmp_path / 'keystore'


def published(out: Path, enclave: str, name: str) -> str:
    """A published enclave file: a regular file readable by its owner only."""
    path = out / 'enclaves' / enclave.lstrip('/') / name
    assert path.is_file() and not path.is_symlink(), path
    assert stat.S_IMODE(path.stat().st_mode) & 0o077 == 0, f'{path} readable by others'
    return path.read_text()


def test_keystore_first_start_publishes_encrypting_enclaves(keystore_run) -> None:
    run, out = keystore_run
    result = run()
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == \
        f'keystore: 2 enclaves (2 new) for ROS_DOMAIN_ID=42 in {out}'
    for enclave in ('/cohab/belief_node', '/cohab/planner_node'):
        for name in ('cert.pem', 'key.pem', 'identity_ca.cert.pem', 'permissions_ca.cert.pem',
                     'permissions.p7s'):
            published(out, enclave, name)
        governance = published(out, enclave, 'governance.p7s')
        assert '<rtps_protection_kind>ENCRYPT</rtps_protection_kind>' in governance
        assert '<id>42</id>' in governance and 'SIGN<' not in governance
    leaked = [p for p in out.rglob('*') if p.is_file() and 'CA PRIVATE KEY' in p.read_text()]
    assert leaked == [] and not (out / 'private').exists()


def test_keystore_later_starts_keep_keys_and_add_new_enclaves(keystore_run) -> None:
    run, out = keystore_run
    assert run().returncode == 0
    cert = published(out, '/cohab/belief_node', 'cert.pem')
    result = run(COHAB_ENCLAVES='/cohab/belief_node /cohab/planner_node /cohab/replay')
    assert result.returncode == 0, result.stderr
    assert '3 enclaves (1 new)' in result.stdout
    assert published(out, '/cohab/belief_node', 'cert.pem') == cert
    published(out, '/cohab/replay', 'key.pem')


def test_keystore_of_another_domain_is_refused_until_rotated(keystore_run) -> None:
    run, out = keystore_run
    assert run().returncode == 0
    cert = published(out, '/cohab/belief_node', 'cert.pem')
    result = run(ROS_DOMAIN_ID='7')
    assert result.returncode == 1
    assert result.stderr.splitlines() == [
        'keystore: the keystore was made for ROS_DOMAIN_ID=42, not 7: run it with --rotate']
    assert published(out, '/cohab/belief_node', 'cert.pem') == cert
    result = run('--rotate', ROS_DOMAIN_ID='7')
    assert result.returncode == 0, result.stderr
    assert published(out, '/cohab/belief_node', 'cert.pem') != cert
    assert '<id>7</id>' in published(out, '/cohab/planner_node', 'governance.p7s')


@pytest.mark.parametrize('args, env, code, message', [
    ((), {'ROS_DOMAIN_ID': 'abc'}, 1, "ROS_DOMAIN_ID 'abc': expected an integer 0..232"),
    ((), {'ROS_DOMAIN_ID': '233'}, 1, "ROS_DOMAIN_ID '233': expected an integer 0..232"),
    ((), {'COHAB_ENCLAVES': ''}, 1, 'COHAB_ENCLAVES names no enclave'),
    ((), {'COHAB_ENCLAVES': 'cohab/x'}, 1, "enclave 'cohab/x': expected an absolute ROS name"),
    ((), {'COHAB_ENCLAVES': ' '.join(f'/e{i}' for i in range(101))}, 1,
     'COHAB_ENCLAVES names 101 enclaves (at most 100)'),
    (('--force',), {}, 2, 'usage: keystore.sh [--rotate]'),
])
def test_keystore_bad_input_is_one_line(keystore_run, args, env, code, message) -> None:
    run, out = keystore_run
    result = run(*args, **env)
    assert result.returncode == code
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr
    assert not out.exists()
