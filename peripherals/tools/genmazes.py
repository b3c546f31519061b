# Design tool for the built-in mazes (see MAZES.md): lays the corridor centre
# line along the reference robot's path and offsets it by ±115 mm, then writes
# src/mazes/m*.maze. Run from peripherals/: python3 tools/genmazes.py
# tests/world/mazes.rs is the check that the result behaves as documented.
import math, sys
MM = 152.4/1400
L = 100.0
STEER = 341/(2048/360)
R = L/math.tan(math.radians(STEER))
NT = round(math.pi/2*R/MM)
SF = 80.0   # sensor forward
HALF = 115.0
D_TURN = 95.0

def arc(p, h, ds, sign):  # sign +1 left (ccw), -1 right
    k = sign/R
    r = 1/k
    h1 = h + ds*k
    return (p[0] + r*(math.sin(h1)-math.sin(h)), p[1] - r*(math.cos(h1)-math.cos(h))), h1

def gen(name, desc, start, heading_deg, legs, goal_after, d_end=None):
    """legs: list of (k straights before the decision point, turn 'L'/'R'/'N'/'G')"""
    p = start; h = math.radians(heading_deg)
    u = (round(math.cos(h)), round(math.sin(h)))
    centre_pts = [(start[0]-u[0]*60, start[1]-u[1]*60)]  # back wall 60 behind rear axle (rear at -25)
    cur_c = start  # a point on the current centre line
    decisions = []
    goal = None
    for (k, t) in legs:
        u = (round(math.cos(h)), round(math.sin(h)))
        # scan points
        for i in range(k):
            decisions.append('S')
        sens = (p[0] + (k*152.4*u[0]) + SF*math.cos(h), p[1] + k*152.4*u[1] + SF*math.sin(h))
        if t in 'LR':
            F_along = (sens[0]*u[0] + sens[1]*u[1]) + D_TURN
            # corner on the current centre line
            lat = (-u[1], u[0])
            c_lat = cur_c[0]*lat[0] + cur_c[1]*lat[1]
            a = F_along - HALF
            C = (u[0]*a + lat[0]*c_lat, u[1]*a + lat[1]*c_lat)
            centre_pts.append(C)
            cur_c = C
            decisions.append(t)
            # robot: k straights then the turn
            p = (p[0] + k*1400*MM*math.cos(h), p[1] + k*1400*MM*math.sin(h))
            p, h = arc(p, h, NT*MM, 1 if t == 'L' else -1)
        elif t == 'N':
            F_along = (sens[0]*u[0] + sens[1]*u[1]) + d_end
            lat = (-u[1], u[0]); c_lat = cur_c[0]*lat[0] + cur_c[1]*lat[1]
            centre_pts.append((u[0]*F_along + lat[0]*c_lat, u[1]*F_along + lat[1]*c_lat))
            decisions.append('N')
            end_wall = True
        else:  # 'G': goal after goal_after straights, corridor continues 600 beyond
            p_along = p[0]*u[0] + p[1]*u[1]
            lat = (-u[1], u[0]); c_lat = cur_c[0]*lat[0] + cur_c[1]*lat[1]
            centre_along_start = p_along + 45   # footprint centre
            g0 = centre_along_start + 152.4*(goal_after-1) + 76
            g1 = g0 + 150
            end = g1 + 400
            centre_pts.append((u[0]*end + lat[0]*c_lat, u[1]*end + lat[1]*c_lat))
            ga = (u[0]*g0 + lat[0]*(c_lat-HALF+10), u[1]*g0 + lat[1]*(c_lat-HALF+10))
            gb = (u[0]*g1 + lat[0]*(c_lat+HALF-10), u[1]*g1 + lat[1]*(c_lat+HALF-10))
            goal = (min(ga[0],gb[0]), min(ga[1],gb[1]), max(ga[0],gb[0]), max(ga[1],gb[1]))
            decisions += ['S']*goal_after
    # boundaries
    def dirs(i):
        a, b = centre_pts[i], centre_pts[i+1]
        l = math.hypot(b[0]-a[0], b[1]-a[1]); return ((b[0]-a[0])/l, (b[1]-a[1])/l)
    n = len(centre_pts)
    left, right = [], []
    for i in range(n):
        ds = []
        if i > 0: ds.append(dirs(i-1))
        if i < n-1: ds.append(dirs(i))
        if len(ds) == 1 or abs(ds[0][0]*ds[1][0]+ds[0][1]*ds[1][1]) > 0.99:
            d = ds[0]; nl = (-d[1], d[0])
            left.append((centre_pts[i][0]+HALF*nl[0], centre_pts[i][1]+HALF*nl[1]))
            right.append((centre_pts[i][0]-HALF*nl[0], centre_pts[i][1]-HALF*nl[1]))
        else:
            n1 = (-ds[0][1], ds[0][0]); n2 = (-ds[1][1], ds[1][0])
            left.append((centre_pts[i][0]+HALF*(n1[0]+n2[0]), centre_pts[i][1]+HALF*(n1[1]+n2[1])))
            right.append((centre_pts[i][0]-HALF*(n1[0]+n2[0]), centre_pts[i][1]-HALF*(n1[1]+n2[1])))
    pts = left + right
    minx = min(q[0] for q in pts) - 50; miny = min(q[1] for q in pts) - 50
    maxx = max(q[0] for q in pts) + 50; maxy = max(q[1] for q in pts) + 50
    sh = lambda q: (round(q[0]-minx, 1), round(q[1]-miny, 1))
    left = [sh(q) for q in left]; right = [sh(q) for q in right]
    f = lambda v: ('%.1f' % v).rstrip('0').rstrip('.')
    out = [f"# {name}: {desc}", "# Generated for the default board (see MAZES.md); corridors 230 mm wide.",
           f"# Expected decisions (paper firmware, th=95): {' '.join(decisions)}",
           f"size {f(maxx-minx)} {f(maxy-miny)}",
           f"start {f(start[0]-minx)} {f(start[1]-miny)} {f(heading_deg)}"]
    if goal:
        a = sh(goal[:2]); b = sh(goal[2:])
        out.append(f"goal {f(a[0])} {f(a[1])} {f(b[0])} {f(b[1])}")
    else:
        out.append(f"goal {f(maxx-minx-40)} {f(maxy-miny-40)} {f(maxx-minx-10)} {f(maxy-miny-10)}   # unreachable")
    out.append("# left-hand wall, from behind the start")
    out.append("path " + "  ".join(f"{f(x)} {f(y)}" for x, y in left))
    out.append("# right-hand wall")
    out.append("path " + "  ".join(f"{f(x)} {f(y)}" for x, y in right))
    out.append(f"# back wall and end wall")
    out.append(f"wall {f(left[0][0])} {f(left[0][1])} {f(right[0][0])} {f(right[0][1])}")
    out.append(f"wall {f(left[-1][0])} {f(left[-1][1])} {f(right[-1][0])} {f(right[-1][1])}")
    open(f"src/mazes/{name}.maze", "w").write("\n".join(out) + "\n")
    print(name, ' '.join(decisions), 'NT', NT, 'R', R)

gen("m1", "the paper's environment: straight, left at a wall ahead and right, right at a wall ahead and left, goal",
    (0.0, 0.0), 90, [(4, 'L'), (5, 'R'), (0, 'G')], 3)
gen("m2", "one straight corridor to the goal", (0.0, 0.0), 90, [(0, 'G')], 8)
gen("m3", "dead end: walls ahead and on both sides, the network answers no movement (11111)",
    (0.0, 0.0), 90, [(3, 'N')], 0, d_end=80.0)
gen("m4", "zig-zag staircase: left, right, left, right with short straights",
    (0.0, 0.0), 90, [(2, 'L'), (2, 'R'), (1, 'L'), (2, 'R'), (0, 'G')], 2)
gen("m5", "long course: six turns (L R R L L R) with long and short straights",
    (0.0, 0.0), 90, [(5, 'L'), (3, 'R'), (6, 'R'), (2, 'L'), (4, 'L'), (1, 'R'), (0, 'G')], 4)
