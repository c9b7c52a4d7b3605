"""The building: a floor plan of corridors and rooms, and its corners (the mappingGT)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoring.engine.data import Landmarks, Origin


@dataclass(frozen=True)
class FloorPlan:
    """A building of `corridors` parallel corridors, each with `rooms_per_side` rectangular
    rooms on both sides, joined at both ends by a hall. All lengths in metres.

    Corridor k runs along x over [0, length] with its floor at y in [k·pitch, k·pitch +
    corridor_width]; the halls lie beyond x = 0 and x = length, across all corridors. Rooms
    are `room_width` along the corridor and `room_depth` deep, walls `wall` thick; each room
    has a door of `door_width` in the middle of its corridor wall.
    """

    corridors: int = 1
    rooms_per_side: int = 6
    room_width: float = 5.0
    room_depth: float = 6.0
    corridor_width: float = 2.4
    wall: float = 0.2
    door_width: float = 1.0
    hall_width: float = 4.0

    def __post_init__(self) -> None:
        if self.corridors < 1 or self.rooms_per_side < 1:
            raise ValueError("a floor plan needs at least one corridor and one room per side")
        lengths = (self.room_width, self.room_depth, self.corridor_width, self.wall)
        if min(*lengths, self.door_width, self.hall_width) <= 0:
            raise ValueError("floor plan lengths must be positive")
        if self.door_width >= self.room_width - self.wall:
            raise ValueError("the door must be narrower than the room")

    @property
    def length(self) -> float:
        """Length of each corridor (m)."""
        return self.rooms_per_side * self.room_width

    @property
    def pitch(self) -> float:
        """Distance between the floors of two neighbouring corridors (m): a corridor, two rows of
        rooms back to back, and their three walls."""
        return self.corridor_width + 2.0 * self.room_depth + 3.0 * self.wall

    @property
    def corner_count(self) -> int:
        """Corners of the plan: 8 per room (4 room corners, 4 door jambs), 2·corridors per hall."""
        return 16 * self.corridors * self.rooms_per_side + 4 * self.corridors

    @classmethod
    def sized_for(cls, corners: int) -> FloorPlan:
        """The smallest plan (no smaller than the default one, about twice as long as wide)
        with at least `corners` corners."""
        corridors = 1
        while True:
            rooms = max(math.ceil((corners - 4 * corridors) / (16 * corridors)), 1)
            if rooms <= 6 * corridors:
                break
            corridors += 1
        return cls(corridors=corridors, rooms_per_side=max(rooms, cls.rooms_per_side))


DEFAULT_PLAN = FloorPlan()


def floor_plan_corners(plan: FloorPlan = DEFAULT_PLAN) -> Landmarks:
    """The mappingGT of `plan`: (K,) ids 1..K and (K, 2) corner positions, metres.

    Per room: its 4 inner corners and the 4 jambs of its door (on the corridor face and the room
    face of the wall); per hall: its 2 outer corners and the ends of the walls between
    corridors. Corners come corridor by corridor, south rooms then north rooms, west to east.
    """
    n, rooms = plan.corridors, plan.rooms_per_side
    half_wall, half_door = plan.wall / 2.0, plan.door_width / 2.0
    floor = np.arange(n)[:, None, None] * plan.pitch  # (n, 1, 1): y of each corridor's floor
    north = np.array([False, True])[None, :, None]  # (1, 2, 1): south rooms, north rooms
    i = np.arange(rooms)[None, None, :]  # (1, 1, R)
    sign = np.where(north, 1.0, -1.0)
    y_face = floor + np.where(north, plan.corridor_width, 0.0)  # the wall's corridor face
    y_in = y_face + sign * plan.wall  # the wall's room face
    y_far = y_in + sign * plan.room_depth  # the room's back wall
    x0 = i * plan.room_width + half_wall
    x1 = (i + 1) * plan.room_width - half_wall
    centre = (i + 0.5) * plan.room_width
    jamb0, jamb1 = centre - half_door, centre + half_door
    shape = (n, 2, rooms)
    xs = [x0, x1, x1, x0, jamb0, jamb1, jamb0, jamb1]
    ys = [y_in, y_in, y_far, y_far, y_face, y_face, y_in, y_in]
    room_xy = np.stack(
        [
            np.stack([np.broadcast_to(x, shape) for x in xs], axis=-1),
            np.stack([np.broadcast_to(y, shape) for y in ys], axis=-1),
        ],
        axis=-1,
    ).reshape(-1, 2)

    top = (n - 1) * plan.pitch + plan.corridor_width
    west, east = -half_wall, plan.length + half_wall
    outer = np.array(
        [
            [west - plan.hall_width, 0.0],
            [west - plan.hall_width, top],
            [east + plan.hall_width, 0.0],
            [east + plan.hall_width, top],
        ]
    )
    k = np.arange(n - 1) * plan.pitch
    # Between corridors k and k+1 the room block's end wall faces the hall: 2 corners per end.
    wall_ends_y = np.column_stack([k + plan.corridor_width, k + plan.pitch]).ravel()
    junctions = np.concatenate(
        [
            np.column_stack([np.full_like(wall_ends_y, west), wall_ends_y]),
            np.column_stack([np.full_like(wall_ends_y, east), wall_ends_y]),
        ]
    )
    xy = np.concatenate([room_xy, outer, junctions])
    return Landmarks(
        ids=np.arange(1, len(xy) + 1),
        xy=xy,
        origin=Origin(name=f"synthetic mappingGT ({n}x{rooms} rooms per side)"),
    )
