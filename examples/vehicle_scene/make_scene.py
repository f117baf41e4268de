#!/usr/bin/python3
"""Writes a small nuScenes-like vehicle scene in trajrt's JSON scene format.

    /usr/bin/python3 examples/vehicle_scene/make_scene.py OUT_DIR

writes OUT_DIR/scene.json and its map raster OUT_DIR/scene_map.bin
(docs/scene_format.md). Deterministic: the same bytes on every run.

The scene: a four-way intersection of two 14 m roads (two 3.5 m lanes each way,
right-hand traffic) on a 120 m x 120 m map at 3 pixels per metre, the layers the
nuScenes VEHICLE map encoder of Trajectron++ was trained on (drivable area, road
dividers, lane dividers; `trajrt inspect build/models/robot.trajrt` shows its
3x100x100 patch). 15 timesteps of dt = 0.5 s; predict at t = 8 (8 steps of
history, 6 of horizon). The ego robot drives east; a car comes the other way, one
brakes towards the intersection from the south, one turns left from the north;
three pedestrians walk on the pavements.

States follow the nuScenes models' layouts: VEHICLE [x, y, vx, vy, ax, ay,
heading, heading rate], PEDESTRIAN [x, y, vx, vy, ax, ay]. As in Trajectron++'s
nuScenes preprocessing, velocities and accelerations are finite differences of
the positions (np.gradient: central inside, one-sided at the ends), the heading
is the direction of travel and its rate the difference of the unwrapped heading.
"""
import json
import math
import os
import sys

DT = 0.5
STEPS = 15                    # timesteps 0..14; predict at t = 8
PX_PER_M = 3                  # the nuScenes maps' resolution
SIZE_M = 120                  # the map covers [0, 120) m on both axes
CENTRE = 60.0                 # the intersection's centre on both axes
LANE = 3.5                    # lane width; two lanes each way
HALF_ROAD = 2 * LANE          # 7 m from the centre line to the kerb


def gradient(values):
    """np.gradient with spacing DT: central differences inside, one-sided at the ends."""
    n = len(values)
    out = []
    for i in range(n):
        if i == 0:
            out.append((values[1] - values[0]) / DT)
        elif i == n - 1:
            out.append((values[-1] - values[-2]) / DT)
        else:
            out.append((values[i + 1] - values[i - 1]) / (2 * DT))
    return out


def unwrap(angles):
    out = [angles[0]]
    for a in angles[1:]:
        d = a - out[-1]
        d -= 2 * math.pi * round(d / (2 * math.pi))
        out.append(out[-1] + d)
    return out


def states(positions, vehicle):
    xs = [p[0] for p in positions]
    ys = [p[1] for p in positions]
    vx, vy = gradient(xs), gradient(ys)
    ax, ay = gradient(vx), gradient(vy)
    rows = [[xs[i], ys[i], vx[i], vy[i], ax[i], ay[i]] for i in range(len(xs))]
    if vehicle:
        heading = unwrap([math.atan2(vy[i], vx[i]) for i in range(len(xs))])
        rate = gradient(heading)
        wrapped = [math.atan2(math.sin(h), math.cos(h)) for h in heading]
        rows = [r + [wrapped[i], rate[i]] for i, r in enumerate(rows)]
    return [[round(v, 6) for v in r] for r in rows]


def straight(start, velocity):
    return [(start[0] + velocity[0] * DT * k, start[1] + velocity[1] * DT * k) for k in range(STEPS)]


def braking_north(x, y0, v0, stop_y):
    """Drives north from y0 at v0, braking evenly to stand at stop_y."""
    decel = v0 * v0 / (2 * (stop_y - y0))
    stop_time = v0 / decel
    out = []
    for k in range(STEPS):
        s = min(k * DT, stop_time)
        out.append((x, y0 + v0 * s - 0.5 * decel * s * s))
    return out


def left_turn_south_to_east(x, y0, speed, radius):
    """Southbound along x, a quarter circle to the left, then eastbound."""
    arc_centre = (x + radius, CENTRE - LANE / 2 + radius)
    straight_len = y0 - arc_centre[1]
    arc_len = math.pi * radius / 2
    out = []
    for k in range(STEPS):
        s = speed * DT * k
        if s <= straight_len:
            out.append((x, y0 - s))
        elif s <= straight_len + arc_len:
            angle = math.pi + (s - straight_len) / radius  # 180 deg -> 270 deg, counter-clockwise
            out.append((arc_centre[0] + radius * math.cos(angle), arc_centre[1] + radius * math.sin(angle)))
        else:
            out.append((arc_centre[0] + (s - straight_len - arc_len), arc_centre[1] - radius))
    return out


def agents():
    south_inner = CENTRE - LANE / 2     # eastbound inner lane (y), southbound inner lane (x)
    north_inner = CENTRE + LANE / 2     # westbound inner lane (y), northbound inner lane (x)
    kerb = CENTRE + HALF_ROAD
    vehicles = [
        ("ego", straight((20.0, south_inner), (8.0, 0.0)), True),
        ("car-west", straight((110.0, north_inner), (-9.0, 0.0)), False),
        ("car-brakes", braking_north(north_inner, 12.0, 9.0, CENTRE - HALF_ROAD - 2.0), False),
        ("car-turns", left_turn_south_to_east(south_inner, 90.0, 6.0, 6.0), False),
    ]
    pedestrians = [
        ("ped-east", straight((32.0, kerb + 1.5), (1.3, 0.0))),
        ("ped-crossing", straight((CENTRE - HALF_ROAD - 2.0, kerb + 4.0), (1.2, 0.05))),
        ("ped-south", straight((CENTRE - HALF_ROAD - 1.5, 48.0), (0.0, -0.9))),
    ]
    out = []
    for name, path, robot in vehicles:
        agent = {"id": name, "type": "VEHICLE", "first_timestep": 0, "states": states(path, True)}
        if robot:
            agent["is_robot"] = True
        out.append(agent)
    for name, path in pedestrians:
        out.append({"id": name, "type": "PEDESTRIAN", "first_timestep": 0, "states": states(path, False)})
    return out


def map_layers():
    """[drivable area, road dividers, lane dividers], each size x size bytes, [x][y]."""
    size = SIZE_M * PX_PER_M
    layers = [bytearray(size * size) for _ in range(3)]
    for i in range(size):
        x = (i + 0.5) / PX_PER_M
        for j in range(size):
            y = (j + 0.5) / PX_PER_M
            on_x_road = abs(y - CENTRE) <= HALF_ROAD
            on_y_road = abs(x - CENTRE) <= HALF_ROAD
            if not (on_x_road or on_y_road):
                continue
            layers[0][i * size + j] = 255
            if on_x_road and on_y_road:
                continue  # no markings inside the intersection
            across = y - CENTRE if on_x_road else x - CENTRE   # offset from the centre line
            along = x if on_x_road else y
            if abs(across) <= 0.35:
                layers[1][i * size + j] = 255
            if abs(abs(across) - LANE) <= 0.2 and (along % 6.0) < 3.0:   # 3 m dashes every 6 m
                layers[2][i * size + j] = 255
    return size, b"".join(bytes(layer) for layer in layers)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_scene.py OUT_DIR")
    out_dir = sys.argv[1]
    os.makedirs(out_dir, exist_ok=True)
    size, data = map_layers()
    with open(os.path.join(out_dir, "scene_map.bin"), "wb") as f:
        f.write(data)
    scene = {
        "dt": DT,
        "agents": agents(),
        "map": {"homography": [[PX_PER_M, 0, 0], [0, PX_PER_M, 0], [0, 0, 1]], "channels": 3,
                "size_x": size, "size_y": size, "data_file": "scene_map.bin",
                "layers": ["drivable area", "road divider", "lane divider"]},
    }
    with open(os.path.join(out_dir, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")
    print("wrote %s (%d agents, %dx%d map)" % (os.path.join(out_dir, "scene.json"), len(scene["agents"]), size, size))


if __name__ == "__main__":
    main()
