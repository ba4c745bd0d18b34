"""Node parameters without ROS: their specs, and the objects they configure.

The nodes declare these with descriptors (description, unit, range); the offline analysis
reads the same names from config/params/monitor.yaml and builds the same objects, so a live
graph and an offline run of one bag are configured alike.
"""
from dataclasses import dataclass

from soilcomp_ros.graph import resolve_config
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.model import CONTACT_MODELS, CompactionModel, depth_grid
from soilcomp_ros.physics.risk import RISK_CLASSES
from soilcomp_ros.pipeline.readings import InputLimits


@dataclass(frozen=True)
class Param:
    """A node parameter: name, default, description, unit and optional range."""

    name: str
    default: object
    description: str
    unit: str = ""
    range: tuple | None = None

    def descriptor(self):
        """Return the rcl_interfaces ParameterDescriptor (description with unit, range)."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

        text = f"{self.description} [{self.unit}]" if self.unit else self.description
        descriptor = ParameterDescriptor(description=text, read_only=True)
        if self.range is not None:
            low, high = self.range
            if isinstance(self.default, float):
                descriptor.floating_point_range = [
                    FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
            elif isinstance(self.default, int):
                descriptor.integer_range = [
                    IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        return descriptor

    def help_line(self) -> str:
        """Return one line for ``--help``."""
        unit = f" [{self.unit}]" if self.unit else ""
        bounds = f" range {self.range[0]}..{self.range[1]}" if self.range else ""
        return f"  {self.name} (default {self.default!r}){unit}{bounds}: {self.description}"


MODEL_PARAMS = (
    Param("vehicle_config", "vehicles/seed000_tractor.yaml",
          "vehicle description YAML (absolute, or relative to the package's config/)"),
    Param("soil_config", "soils/seed000_black_soil.yaml",
          "soil description YAML (absolute, or relative to the package's config/)"),
    Param("contact_model", "keller", f"tire contact model: one of {', '.join(CONTACT_MODELS)}"),
    Param("concentration_factor", 0.0,
          "Frohlich concentration factor v; 0 takes the soil description's", "", (0.0, 10.0)),
    Param("cone_index", 0.0, "soil cone index for the 'paper' contact model; 0 if unused", "Pa",
          (0.0, 1e8)),
    Param("risk_classes", "terranimo",
          f"risk classes of stress / precompression stress: one of {', '.join(RISK_CLASSES)}"),
    Param("contact_cell", 0.02,
          "side of the cells that discretise a tire's contact patch", "m", (0.005, 0.05)),
    Param("depth_step", 0.025,
          "spacing of the depths of the stress profiles, from 0 to 1 m (the stress node's "
          "work is proportional to the number of depths)", "m", (0.005, 0.25)),
    Param("risk_min_depth", 0.0,
          "assess compaction risk at this depth and below (0: the whole profile)", "m",
          (0.0, 1.0)),
)


def build_model(values: dict) -> CompactionModel:
    """Return the CompactionModel the MODEL_PARAMS ``values`` describe.

    Raises
    ------
    ValueError
        (ConfigError included) naming the file and key, or the parameter, that is wrong.
    """
    if values["contact_model"] not in CONTACT_MODELS:
        raise ValueError(f"parameter contact_model: {values['contact_model']!r} is not one of "
                         f"{', '.join(CONTACT_MODELS)}")
    if values["risk_classes"] not in RISK_CLASSES:
        raise ValueError(f"parameter risk_classes: {values['risk_classes']!r} is not one of "
                         f"{', '.join(RISK_CLASSES)}")
    vehicle = load_vehicle(resolve_config(values["vehicle_config"]))
    soil = load_soil(resolve_config(values["soil_config"]))
    return CompactionModel(vehicle, soil, contact_model=values["contact_model"],
                           concentration_factor=values["concentration_factor"] or None,
                           cone_index_pa=values["cone_index"] or None,
                           risk_classes=values["risk_classes"],
                           risk_min_depth_m=values["risk_min_depth"],
                           wheel_cell_m=values["contact_cell"],
                           depths_m=depth_grid(values["depth_step"]))


#: Input handling of the dynamics node (soilcomp_ros.pipeline.readings).
INPUT_PARAMS = (
    Param("publish_rate", 10.0,
          "largest rate of loads and patches, in sample time (0: every IMU sample); "
          "each output is computed from the IMU sample that is due", "Hz", (0.0, 1000.0)),
    Param("imu_timeout", 0.5, "IMU older than this is stale", "s", (0.01, 60.0)),
    Param("speed_timeout", 1.0, "ground speed older than this is stale", "s", (0.01, 60.0)),
    Param("hitch_timeout", 1.0, "hitch force older than this is stale", "s", (0.01, 60.0)),
    Param("tire_pressure_timeout", 5.0, "tire pressure older than this is stale", "s",
          (0.1, 600.0)),
    Param("max_acceleration", 20.0, "largest plausible |acceleration| per axis", "m/s^2",
          (1.0, 200.0)),
    Param("max_speed", 15.0, "largest plausible ground speed", "m/s", (0.1, 100.0)),
    Param("max_hitch_force", 300e3, "largest plausible |hitch force| per axis", "N",
          (1e3, 1e7)),
    Param("ambient_pressure", 101325.0,
          "atmospheric pressure subtracted from FluidPressure (absolute) to get the "
          "inflation (gauge) pressure", "Pa", (50e3, 110e3)),
    Param("min_tire_pressure", 20e3, "smallest plausible inflation pressure", "Pa",
          (0.0, 1e6)),
    Param("max_tire_pressure", 1e6, "largest plausible inflation pressure", "Pa",
          (1e4, 1e7)),
)


def input_limits(values: dict) -> InputLimits:
    """Return the InputLimits the INPUT_PARAMS ``values`` describe (s, m/s2, m/s, N, Pa)."""
    return InputLimits(
        imu_timeout_s=values["imu_timeout"], speed_timeout_s=values["speed_timeout"],
        hitch_timeout_s=values["hitch_timeout"],
        tire_pressure_timeout_s=values["tire_pressure_timeout"],
        max_acceleration_mps2=values["max_acceleration"], max_speed_mps=values["max_speed"],
        max_hitch_force_n=values["max_hitch_force"], ambient_pressure_pa=values["ambient_pressure"],
        min_tire_pressure_pa=values["min_tire_pressure"],
        max_tire_pressure_pa=values["max_tire_pressure"])
