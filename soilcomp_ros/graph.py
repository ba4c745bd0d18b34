"""The node graph description (config/graph.yaml), shared by the launch file and the CLI.

No rclpy here: the launch file and ``soilcomp monitor`` both turn the same :class:`NodeSpec`
list into processes.
"""
import os
import signal
from dataclasses import dataclass
from pathlib import Path

import yaml

PACKAGE = "soilcomp_ros"
GROUPS = ("monitor", "monitor_one_process", "bridges", "foxglove")
@dataclass(frozen=True)
class NodeSpec:
    """One process of the graph: node name, executable in lib/soilcomp_ros, parameter files.

    An empty name leaves the names of the process's nodes as they are (several nodes in one
    process, which a ``__node`` remap would all rename).
    """

    name: str
    executable: str
    parameters: tuple


def share_dir() -> Path:
    """Return the package's share directory: config/, msg/ (and bags/ where installed).

    The colcon install's share/soilcomp_ros when ROS finds it, else the copy a ``pip install``
    puts beside the package (soilcomp_ros/share), else the source tree.
    """
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(PACKAGE))
    except (ImportError, LookupError):
        bundled = Path(__file__).resolve().parent / "share"
        return bundled if bundled.is_dir() else Path(__file__).resolve().parents[1]


def config_dir() -> Path:
    """Return the package's config directory."""
    return share_dir() / "config"


def bags_dir() -> Path:
    """Return the directory of the bundled bags."""
    return share_dir() / "bags"


def resolve_config(path: str) -> Path:
    """Return ``path`` as is when absolute, else relative to :func:`config_dir`."""
    return Path(path) if os.path.isabs(path) else config_dir() / path


def command_line_config(value: str) -> Path:
    """Resolve a config path given on a command line: existing relative to cwd, else config/."""
    return Path(value).resolve() if Path(value).exists() else resolve_config(value)


def load_graph(groups=("monitor",), path=None) -> list:
    """Return the NodeSpecs of ``groups`` from graph.yaml, parameter files resolved.

    Raises
    ------
    ValueError
        On an unknown group, a malformed entry, or a parameter file that does not exist.
    """
    path = Path(path) if path else config_dir() / "graph.yaml"
    graph = yaml.safe_load(path.read_text()) or {}
    specs = []
    for group in groups:
        if group not in GROUPS or group not in graph:
            raise ValueError(f"{path}: no node group {group!r} (groups: {', '.join(GROUPS)})")
        for i, entry in enumerate(graph[group]):
            where = f"{path}: {group}[{i}]"
            if not isinstance(entry, dict) or set(entry) != {"name", "executable", "parameters"}:
                raise ValueError(f"{where}: needs exactly name, executable, parameters")
            files = tuple(str(resolve_config(p)) for p in entry["parameters"])
            for file in files:
                if not os.path.exists(file):
                    raise ValueError(f"{where}.parameters: {file} does not exist")
            specs.append(NodeSpec(entry["name"], entry["executable"], files))
    return specs


def executable_path(executable: str) -> Path:
    """Return the path of an executable in ``lib/soilcomp_ros`` (where ``ros2 run`` looks)."""
    from ament_index_python.packages import get_package_prefix

    path = Path(get_package_prefix(PACKAGE)) / "lib" / PACKAGE / executable
    if not path.exists():
        raise ValueError(f"{path} does not exist: is the package built (scripts/setup.sh)?")
    return path


def foxglove_view(params_files=(), layout=None) -> str:
    """Return where the Foxglove node serves (its parameter file, then ``params_files``).

    ``layout`` says where the layout is (default config/foxglove/soilcomp.json, that of a
    graph in the root namespace).
    """
    from soilcomp_ros.pipeline.params import foxglove_url

    files = [*load_graph(["foxglove"])[0].parameters, *params_files]
    layout = layout or config_dir() / "foxglove" / "soilcomp.json"
    return (f"Foxglove live view on {foxglove_url(files)} (Foxglove: open connection, "
            f"Foxglove WebSocket; layout {layout})")


CHAIN_NODES = ("dynamics", "stress", "comparator", "map", "advisor")
"""The nodes of the estimation chain (one process each, or all in ``estimation_graph``)."""


def spec_nodes(spec: NodeSpec) -> tuple:
    """Return the names of the nodes ``spec``'s process runs."""
    return (spec.name,) if spec.name else CHAIN_NODES


def check_parameter_files(specs, params_files=()) -> None:
    """Check every parameter file the processes of ``specs`` will read, before they start.

    Raises
    ------
    ValueError
        One line naming the file: what rcl would refuse (missing, not YAML, not node sections)
        or a node would refuse (a parameter it does not have, a value out of range).
    """
    from soilcomp_ros.pipeline.params import params_file_values

    for spec in specs:
        for file in (*spec.parameters, *params_files):
            params_file_values(file, spec_nodes(spec))


TOOLS_ENCLAVE = "/soilcomp/tools"
"""SROS2 enclave of the soilcomp commands' own nodes (player, recorder, bridge bring-up)."""


def enclave_of(spec: NodeSpec) -> str:
    """Return the SROS2 enclave of ``spec``'s process (config/security/policy.xml)."""
    return f"/soilcomp/{spec.name or spec.executable}"


def security_args(enclave: str) -> list:
    """Return the ROS arguments that put a process in ``enclave`` when SROS2 is on.

    Only with ROS_SECURITY_ENABLE=true (docs/security.md): ``["--ros-args", "--enclave",
    enclave]``; otherwise none.
    """
    if os.environ.get("ROS_SECURITY_ENABLE", "").lower() != "true":
        return []
    return ["--ros-args", "--enclave", enclave]


def node_command(spec: NodeSpec, use_sim_time: bool = False, namespace: str = "",
                 params_files=()) -> list:
    """Return the command line that starts ``spec`` as ``ros2 run`` would.

    With SROS2 on (ROS_SECURITY_ENABLE=true) the process runs in its enclave,
    :func:`enclave_of`.

    Parameters
    ----------
    spec : NodeSpec
        The node.
    use_sim_time : bool
        Follow /clock.
    namespace : str
        Namespace of the node and its relative topics (e.g. ``/tractor1``); "" for none.
    params_files : sequence of path
        Parameter files read after the spec's own (:func:`overrides_file` writes one).
    """
    command = [str(executable_path(spec.executable)), "--ros-args"]
    if spec.name:
        command += ["-r", f"__node:={spec.name}"]
    if namespace and check_namespace(namespace) != "/":
        command += ["-r", f"__ns:={check_namespace(namespace)}"]
    for file in (*spec.parameters, *params_files):
        command += ["--params-file", str(file)]
    command += security_args(enclave_of(spec))[1:]
    return command + ["-p", f"use_sim_time:={str(use_sim_time).lower()}"]


def overrides_file(path, specs, overrides: dict) -> Path:
    """Write ``overrides`` as a parameter file for the nodes of ``specs``; return its path.

    One section per node, ``/**/<node>`` (any namespace), with the overrides the node
    declares. Read after the nodes' own files it outranks them: a ``-p name:=value`` would
    not, being a ``/**`` section, which rcl ranks below a file's ``/**/<node>`` section.
    """
    from soilcomp_ros.pipeline.params import NODE_PARAMS, node_section

    sections = {}
    for node in (n for spec in specs for n in spec_nodes(spec)):
        names = {p.name for p in NODE_PARAMS[node]}
        sections[node_section(node)] = {"ros__parameters": {
            k: v for k, v in overrides.items() if k in names}}
    path = Path(path)
    path.write_text(yaml.safe_dump(sections, sort_keys=False))
    return path


def check_namespace(namespace: str) -> str:
    """Return ``namespace`` made absolute (``tractor1`` -> ``/tractor1``), checked.

    Raises
    ------
    ValueError
        When it is not a valid ROS namespace (letters, digits, _ and /, no //).
    """
    name = namespace if namespace.startswith("/") else f"/{namespace}"
    name = name.rstrip("/") or "/"
    tokens = name.strip("/").split("/") if name != "/" else []
    if not all(t and (t[0].isalpha() or t[0] == "_") and all(c.isalnum() or c == "_" for c in t)
               for t in tokens):
        raise ValueError(f"namespace {namespace!r} is not a valid ROS namespace (tokens of "
                         "letters, digits and _, not starting with a digit, separated by /)")
    return name


def die_with_parent() -> None:
    """In a child process: ask for SIGTERM when the parent dies (Linux prctl), even by SIGKILL.

    Called between fork and exec (``preexec_fn``); kept across the exec of the launcher.
    """
    import ctypes

    pr_set_pdeathsig = 1
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(pr_set_pdeathsig, signal.SIGTERM, 0, 0, 0)


def child_environment(env=None) -> dict:
    """Return the environment of a child process: no working directory on its module path.

    ``env`` (default: this process's) with PYTHONSAFEPATH=1 (a ``python -m`` or ``-c`` child
    does not put its working directory first on sys.path) and without the PYTHONPATH entries
    that are empty or relative (Python reads those as the working directory, or below it).
    """
    env = dict(os.environ if env is None else env)
    env["PYTHONSAFEPATH"] = "1"
    if "PYTHONPATH" in env:
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in env["PYTHONPATH"].split(os.pathsep) if os.path.isabs(p))
    return env


DISCOVERY_VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
DISCOVERY = {"localhost": "LOCALHOST", "subnet": "SUBNET"}
"""``--discovery`` (and the launch argument ``discovery``) -> ROS_AUTOMATIC_DISCOVERY_RANGE."""


def set_discovery(discovery: str | None) -> str:
    """Set this process's (and so its children's) DDS discovery range; return it.

    ``discovery`` "localhost" or "subnet"; None keeps ROS_AUTOMATIC_DISCOVERY_RANGE as the user
    set it, LOCALHOST when it is not set: by default no other host can join the graph.
    """
    if discovery is not None:
        os.environ[DISCOVERY_VARIABLE] = DISCOVERY[discovery]
    return os.environ.setdefault(DISCOVERY_VARIABLE, DISCOVERY["localhost"])


def start_process(command, stdout=None, stderr=None, env=None, text=False):
    """Start ``command`` as a child that dies with this process (see :func:`die_with_parent`).

    Its environment is ``env`` (default: this process's) made safe by
    :func:`child_environment`.
    """
    import subprocess

    return subprocess.Popen(command, stdout=stdout, stderr=stderr, env=child_environment(env),
                            text=text, preexec_fn=die_with_parent)


def start_nodes(specs, use_sim_time: bool = False, env=None, stdout=None, namespace: str = "",
                params_files=()) -> list:
    """Start every node of ``specs`` as its own process; return the Popen objects.

    The nodes die with this process, also when it is killed (:func:`die_with_parent`);
    ``params_files`` are read after each spec's own.
    """
    import subprocess

    return [start_process(node_command(spec, use_sim_time, namespace, params_files), env=env,
                          stdout=stdout,
                          stderr=subprocess.STDOUT if stdout is not None else None)
            for spec in specs]


def stop_nodes(processes, timeout_s: float = 10.0) -> list:
    """Interrupt (SIGINT), then kill what is left; return the exit codes."""
    import subprocess

    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
    codes = []
    for process in processes:
        try:
            codes.append(process.wait(timeout=timeout_s))
        except subprocess.TimeoutExpired:
            process.kill()
            codes.append(process.wait())
    return codes


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def call_on_stop_signal(on_signal) -> None:
    """Call ``on_signal(signum)`` from a watcher thread at the first SIGINT or SIGTERM.

    The kernel hands a process signal to any thread that does not block it (numpy's BLAS
    threads, started at import, are such threads), and Python's C-level handler then only
    marks it for the main thread, which may sit in rclpy's wait for ever. So the handler's
    wake-up byte, written from whichever thread took the signal, is what the watcher reads;
    the Python-level handler does nothing, and nothing interrupts a call into rclpy midway.
    Later signals are ignored while the process shuts down. Call from the main thread; the
    watcher holds both ends of the wake-up socket open.
    """
    import socket
    import threading

    reader, writer = socket.socketpair()
    writer.setblocking(False)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: None)
    signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)

    def watch(reader, writer):
        on_signal(reader.recv(1)[0])

    threading.Thread(target=watch, args=(reader, writer), name="stop-signal",
                     daemon=True).start()


def interrupt_on_signals() -> None:
    """Make SIGINT and SIGTERM raise KeyboardInterrupt in the main thread.

    Set explicitly because a process started in the background inherits SIGINT ignored.
    """
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
