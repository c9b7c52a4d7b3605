"""The `[[robots]]` of a multi-robot manifest (`bp = "multirobot-slam"` or
`"multirobot-mapping"`): one trajectory per component dataset, each with its own item 15.

    [[robots]]
    component = "R1"                          # the robot's number on the dataset's page
    trajectory = "robot1.csv"                 # item 13, on the common timeline
    rt = { source = "fit-trajectory" }        # item 15 (default: fitted to its poseGT)

    [[robots]]
    component = "R2"
    trajectory = "robot2.csv"
    rt = { source = "value", x = 0.0, y = 0.0, theta = 0.0 }   # given in the GT frame

The API's `robots` field lists them in this order, and their files go as `robot_0`,
`robot_1`, …
"""

from __future__ import annotations

from dataclasses import dataclass

from rawseeds_client.manifest_reader import ManifestReader

MULTIROBOT_BPS = ("multirobot-slam", "multirobot-mapping")
RT_SOURCES = ("value", "fit-trajectory", "fit-corners")
_ROBOT_KEYS = ("component", "trajectory", "rt")
_RT_KEYS = ("source", "x", "y", "theta")


@dataclass(frozen=True)
class Robot:
    component: str
    trajectory: str  # relative to the folder
    rt_source: str = "fit-trajectory"
    rt_value: tuple[float, float, float] | None = None

    def field(self) -> dict[str, object]:
        """This robot's entry of the API's `robots` field."""
        rt: dict[str, object] = {"source": self.rt_source}
        if self.rt_value is not None:
            rt.update(zip(("x", "y", "theta"), self.rt_value, strict=True))
        return {"component": self.component, "rt": rt}


def read_robots(reader: ManifestReader, data: dict, *, bp: str) -> list[Robot]:
    """The manifest's robots: required for a multi-robot BP, refused for any other."""
    robots = data.get("robots")
    if bp not in MULTIROBOT_BPS:
        if robots is not None:
            reader.problem("robots", f"[[robots]] go with a multi-robot BP, not with bp {bp!r}")
        return []
    if not isinstance(robots, list) or not robots:
        reader.problem(
            "robots" if robots is not None else "bp",
            f"bp = {bp!r}: give one [[robots]] table per component dataset "
            "(component, trajectory, rt)",
        )
        return []
    read = [_robot(reader, robot, index) for index, robot in enumerate(robots)]
    seen: dict[str, int] = {}
    for index, robot in enumerate(read):
        if robot is None:
            continue
        if robot.component in seen:
            reader.problem(
                f"robots[{index}]",
                f"robots[{index}] repeats robots[{seen[robot.component]}]: robot {robot.component}",
            )
        seen.setdefault(robot.component, index)
    return [robot for robot in read if robot is not None]


def _robot(reader: ManifestReader, robot: object, index: int) -> Robot | None:
    where = f"robots[{index}]"
    if not isinstance(robot, dict):
        reader.problem(where, f"{where} must be a table {{ component, trajectory, rt }}")
        return None
    reader.unknown_keys(robot, _ROBOT_KEYS, where)
    component = reader.string(robot, "component", where, required=True)
    trajectory = None
    if "trajectory" in robot:
        trajectory = reader.path(robot["trajectory"], f"{where}.trajectory")
    else:
        reader.problem(where, f"{where}.trajectory (item 13 of this robot) is missing")
    source, value = _rt(reader, robot, where)
    if component is None or trajectory is None or source is None:
        return None
    return Robot(component, trajectory, source, value)


def _rt(
    reader: ManifestReader, robot: dict, where: str
) -> tuple[str | None, tuple[float, float, float] | None]:
    rt = reader.table(robot, "rt", where, required=False)
    if rt is None:
        return "fit-trajectory", None
    name = f"{where}.rt"
    reader.unknown_keys(rt, _RT_KEYS, name)
    source = reader.string(rt, "source", name, required=True)
    if source is not None and source not in RT_SOURCES:
        reader.problem(
            f"{name}.source", f"{name}.source {source!r} is not one of {', '.join(RT_SOURCES)}"
        )
        return None, None
    values = [reader.number(rt, key, name) for key in ("x", "y", "theta")]
    if source == "value":
        if None in values:
            reader.problem(name, f"{name}: an RT given as a value needs x, y and theta")
            return None, None
        return source, (values[0], values[1], values[2])
    if any(key in rt for key in ("x", "y", "theta")):
        reader.problem(name, f'{name}: x, y, theta only go with source = "value"')
    return source, None
