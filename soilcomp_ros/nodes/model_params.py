"""The parameters that choose the physics model, shared by dynamics, stress and comparator.

All three nodes read the same vehicle, soil and model settings (config/params/monitor.yaml sets
them once for ``/**``), so their results describe the same machine on the same soil.
"""
from soilcomp_ros.graph import resolve_config
from soilcomp_ros.nodes.common import Param
from soilcomp_ros.physics.config import load_soil, load_vehicle
from soilcomp_ros.physics.model import CONTACT_MODELS, CompactionModel
from soilcomp_ros.physics.risk import RISK_CLASSES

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
                           wheel_cell_m=values["contact_cell"])
