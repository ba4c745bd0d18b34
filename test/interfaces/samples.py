"""Messages of the package filled with distinct non-default values, for round-trip tests."""
import itertools

import numpy as np

import soilcomp_ros.msg as soilcomp_msg

MESSAGE_NAMES = sorted(name for name in dir(soilcomp_msg) if name[0].isupper())


def fill(msg_class, counter=None):
    """Return an instance of the rclpy ``msg_class`` with every field set to a distinct value."""
    counter = counter if counter is not None else itertools.count(1)
    msg = msg_class()
    for field, type_name in msg_class.get_fields_and_field_types().items():
        setattr(msg, field, _value(type_name, counter))
    return msg


def _value(type_name, counter):
    if type_name.startswith("sequence<"):
        inner = type_name[len("sequence<"):-1]
        values = [_value(inner, counter) for _ in range(3)]
        return np.array(values) if inner == "double" else values
    n = next(counter)
    if type_name == "double":
        return n + 0.25
    if type_name in ("uint8", "octet"):
        return n % 3
    if type_name in ("int32", "uint32"):
        return n
    if type_name == "boolean":
        return n % 2 == 1
    if type_name == "string":
        return f"value_{n}"
    package, name = type_name.split("/")
    module = __import__(f"{package}.msg", fromlist=[name])
    return fill(getattr(module, name), counter)


def to_rosbags(msg, typestore):
    """Convert an rclpy message into the rosbags dataclass of the same type."""
    package = type(msg).__module__.split(".")[0]
    cls = typestore.types[f"{package}/msg/{type(msg).__name__}"]
    kwargs = {}
    for field, type_name in type(msg).get_fields_and_field_types().items():
        value = getattr(msg, field)
        if type_name == "sequence<double>":
            value = np.asarray(value, dtype=np.float64)
        elif type_name == "sequence<string>":
            value = list(value)
        elif type_name.startswith("sequence<"):
            value = [to_rosbags(item, typestore) for item in value]
        elif "/" in type_name:
            value = to_rosbags(value, typestore)
        kwargs[field] = value
    return cls(**kwargs)
