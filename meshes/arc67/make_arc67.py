#!/usr/bin/env python3
"""Writes the ARC67 example the way third-party CAD tools write pumps (run from this folder).

A 6/7 circular-arc gerotor (outer teeth: arcs of radius r on a circle R; inner rotor: the exact
envelope, i.e. the arc-centre locus offset inward by r) with ZERO clearance, as a designer gets
it from a script-based CAD tool such as OpenSCAD:

- arc67_pair.stl: ONE ASCII STL holding both parts side by side (outer ring at the origin turned
  by 5 deg, inner rotor one ring diameter along +x turned by 17 deg), z from 0 to 10 mm, vertices
  printed with 7 significant digits like OpenSCAD, the outlines sampled like spline segments
  (uneven spacing) with back-steps of the polar angle below a micrometre where a flank crosses
  the pitch circle (repeated knots of a spline export);
- arc67_suction.txt, arc67_delivery.txt: kidneys in the housing frame.

Nothing here uses gerosim: the expected values in tests come from the closed form of the same
curves (tests/unit/geometry/analytic_gerotor.cpp).
"""
import math

ZI, E, R, r, ROOT, WIDTH = 6, 2.0, 18.0, 6.0, 16.5, 10.0
ZO = ZI + 1
RIM, BORE = 30.0, 5.0
OUTER_TURN_DEG, INNER_TURN_DEG, INNER_AT_X = 5.0, 17.0, 2 * RIM
BACK_STEP_MM = 0.0006  # below gerosim's 1 um star-shape tolerance


def locus(t):
    return (R * math.cos(t) - E * math.cos(ZO * t), R * math.sin(t) - E * math.sin(ZO * t))


def locus_d(t):
    return (-R * math.sin(t) + ZO * E * math.sin(ZO * t), R * math.cos(t) - ZO * E * math.cos(ZO * t))


def inner_outline():
    """Envelope of the outer tooth arcs (zero clearance), uneven 'spline' spacing."""
    pts = []
    n = 2400
    for i in range(n):
        u = i / n
        t = 2 * math.pi * (u + 0.15 * math.sin(2 * math.pi * ZI * u) / (2 * math.pi * ZI))  # uneven
        cx, cy = locus(t)
        dx, dy = locus_d(t)
        length = math.hypot(dx, dy)
        pts.append((cx - r * dy / length, cy + r * dx / length))
    return with_back_steps(pts, ZI * E)


def outer_outline():
    """Tooth arcs joined by pocket arcs of radius ROOT, counter-clockwise."""
    cos_alpha = (R * R + r * r - ROOT * ROOT) / (2 * R * r)
    alpha = math.acos(cos_alpha)
    jx, jy = R + r * math.cos(math.pi - alpha), r * math.sin(math.pi - alpha)
    beta = math.atan2(jy, jx)
    pts = []
    for k in range(ZO):
        phi = 2 * math.pi * k / ZO
        for i in range(120):  # tooth arc, clockwise about its centre
            a = math.pi + alpha - 2 * alpha * (i / 120) ** 1.1
            pts.append(rot((R + r * math.cos(a), r * math.sin(a)), phi))
        for i in range(40):  # pocket to the next tooth
            a = beta + (2 * math.pi / ZO - 2 * beta) * i / 40
            pts.append(rot((ROOT * math.cos(a), ROOT * math.sin(a)), phi))
    return with_back_steps(pts, ZO * E)


def with_back_steps(pts, pitch_radius):
    """After every vertex at which the outline crosses the pitch circle, a repeated knot moved
    back along the polar direction by BACK_STEP_MM: the polar angle steps back there."""
    out = []
    for i, p in enumerate(pts):
        out.append(p)
        q = pts[(i + 1) % len(pts)]
        if (math.hypot(*p) - pitch_radius) * (math.hypot(*q) - pitch_radius) < 0:
            rho = math.hypot(*p)
            tx, ty = -p[1] / rho, p[0] / rho  # counter-clockwise tangent of the polar angle
            out.append((p[0] - BACK_STEP_MM * tx, p[1] - BACK_STEP_MM * ty))
    return out


def rot(p, a):
    c, s = math.cos(a), math.sin(a)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


def circle(radius, n):
    return [(radius * math.cos(2 * math.pi * i / n), radius * math.sin(2 * math.pi * i / n)) for i in range(n)]


def zipper(a, b):
    """Triangles between two loops both star-shaped about the origin (by polar angle)."""
    def start(loop):
        i = min(range(len(loop)), key=lambda j: math.atan2(loop[j][1], loop[j][0]) % (2 * math.pi))
        return loop[i:] + loop[:i]
    a, b = start(a), start(b)
    ang = lambda p: math.atan2(p[1], p[0]) % (2 * math.pi)
    i = j = 0
    tris = []
    while i < len(a) or j < len(b):
        ai, bj = a[i % len(a)], b[j % len(b)]
        a_next_angle = ang(a[(i + 1) % len(a)]) if i + 1 < len(a) else 2 * math.pi + ang(a[0])
        b_next_angle = ang(b[(j + 1) % len(b)]) if j + 1 < len(b) else 2 * math.pi + ang(b[0])
        if j >= len(b) or (i < len(a) and a_next_angle <= b_next_angle):
            tris.append((ai, a[(i + 1) % len(a)], bj))
            i += 1
        else:
            tris.append((ai, b[(j + 1) % len(b)], bj))
            j += 1
    return tris


def solid(outer_loop, inner_loop, turn_deg, shift_x):
    """Facets of the extruded ring between outer_loop (CCW) and the hole inner_loop (CCW)."""
    place = lambda p: (lambda q: (q[0] + shift_x, q[1]))(rot(p, math.radians(turn_deg)))
    facets = []
    for (p, q, s) in zipper(outer_loop, inner_loop):
        p, q, s = place(p), place(q), place(s)
        area = (q[0] - p[0]) * (s[1] - p[1]) - (q[1] - p[1]) * (s[0] - p[0])
        top = (p, q, s) if area > 0 else (p, s, q)
        facets.append(tuple((x, y, WIDTH) for x, y in top))
        facets.append(tuple((x, y, 0.0) for x, y in reversed(top)))
    for loop, outward in ((outer_loop, True), (inner_loop, False)):
        for i in range(len(loop)):
            a, b = place(loop[i]), place(loop[(i + 1) % len(loop)])
            if not outward:
                a, b = b, a
            facets.append(((a[0], a[1], 0.0), (b[0], b[1], 0.0), (b[0], b[1], WIDTH)))
            facets.append(((a[0], a[1], 0.0), (b[0], b[1], WIDTH), (a[0], a[1], WIDTH)))
    return facets


def write_stl(path, facets):
    with open(path, "w") as out:
        out.write("solid OpenSCAD_Model\n")
        for f in facets:
            out.write("  facet normal 0 0 0\n    outer loop\n")
            for v in f:
                out.write("      vertex %.7g %.7g %.7g\n" % v)
            out.write("    endloop\n  endfacet\n")
        out.write("endsolid OpenSCAD_Model\n")


def kidney(a0_deg, a1_deg, path, name):
    r_in, r_out, c = (R - E - r) + 0.5, ROOT - 0.5, (E, 0.0)
    a0, a1 = math.radians(a0_deg), math.radians(a1_deg)
    pts = [(r_out * math.cos(a0 + (a1 - a0) * i / 60), r_out * math.sin(a0 + (a1 - a0) * i / 60)) for i in range(61)]

    def on_inner(a):
        u = (math.cos(a), math.sin(a))
        b = u[0] * c[0]
        s = b + math.sqrt(b * b - c[0] ** 2 + r_in ** 2)
        return math.atan2(s * u[1] - c[1], s * u[0] - c[0])
    b1, b0 = on_inner(a1), on_inner(a0)
    if b0 > b1:
        b0 -= 2 * math.pi
    pts += [(c[0] + r_in * math.cos(b1 + (b0 - b1) * i / 40), c[1] + r_in * math.sin(b1 + (b0 - b1) * i / 40))
            for i in range(41)]
    with open(path, "w") as out:
        out.write("# %s kidney of ARC67, housing frame, mm (make_arc67.py)\n" % name)
        for p in pts:
            out.write("%.9f %.9f\n" % p)


if __name__ == "__main__":
    facets = solid(circle(RIM, 360), outer_outline(), OUTER_TURN_DEG, 0.0)
    # The inner rotor: its outline is the outer loop, the bore the hole.
    facets += solid(inner_outline(), circle(BORE, 120), INNER_TURN_DEG, INNER_AT_X)
    write_stl("arc67_pair.stl", facets)
    kidney(20, 160, "arc67_suction.txt", "suction")
    kidney(200, 340, "arc67_delivery.txt", "delivery")
