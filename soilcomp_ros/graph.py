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
GROUPS = ("monitor", "bridges")
DDS_PROFILE = Path(__file__).with_name("fastdds.xml")


def use_dds_profile() -> bool:
    """Make this process's Fast DDS writers send heartbeats every 10 ms (fastdds.xml).

    A reader acknowledges samples, and asks again for those it lost in transport, only on a
    heartbeat: with the default 3 s period, lossless replay waits up to 3 s for each
    acknowledgement, and a sample lost on a loaded machine arrives seconds late. Call before
    ``rclpy.init``; nothing changes when a profile file is set in the environment already.

    Returns
    -------
    bool
        True when the package's profile was put in the environment.
    """
    if os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE") or \
            os.environ.get("FASTDDS_DEFAULT_PROFILES_FILE"):
        return False
    os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(DDS_PROFILE)
    return True


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph: node name, executable in lib/soilcomp_ros, parameter files."""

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


def node_command(spec: NodeSpec, use_sim_time: bool = False, overrides=None) -> list:
    """Return the command line that starts ``spec`` as ``ros2 run`` would.

    Parameters
    ----------
    spec : NodeSpec
        The node.
    use_sim_time : bool
        Follow /clock.
    overrides : dict, optional
        Parameters set after the parameter files (``-p name:=value``), for every node.
    """
    command = [str(executable_path(spec.executable)), "--ros-args", "-r", f"__node:={spec.name}"]
    for file in spec.parameters:
        command += ["--params-file", file]
    settings = {"use_sim_time": use_sim_time, **(overrides or {})}
    for name, value in settings.items():
        command += ["-p", f"{spec.name}:{name}:={_override_text(value)}"]  # beats the files
    return command


def _override_text(value) -> str:
    """Return ``value`` as a ``-p`` override, which rcl reads as YAML.

    A string that YAML would read as something else (empty, "true", "1.5") is quoted.
    """
    if isinstance(value, bool):
        return str(value).lower()
    text = str(value)
    if isinstance(value, str):
        try:
            plain = bool(text) and yaml.safe_load(text) == text
        except yaml.YAMLError:
            plain = False
        if not plain:
            return "'" + text.replace("'", "''") + "'"
    return text


def start_nodes(specs, use_sim_time: bool = False, overrides=None, env=None,
                stdout=None) -> list:
    """Start every node of ``specs`` as its own process; return the Popen objects."""
    import subprocess

    return [subprocess.Popen(node_command(spec, use_sim_time, overrides), env=env,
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


def interrupt_on_signals() -> None:
    """Make SIGINT and SIGTERM raise KeyboardInterrupt in the main thread.

    Set explicitly because a process started in the background inherits SIGINT ignored.
    """
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
