#!/usr/bin/env python3
"""Writes the PINRING89 example (run from this folder): a cycloidal disc of 8 lobes running in a
ring of 9 cylindrical pins, the pins seated in a 20.5 mm ring bore (the disc tips, at 20 mm, pass 0.5 mm inside it), as a disc drawn in CAD.

The disc is the exact envelope of the pins (the pin-centre epitrochoid offset inward by the pin
radius) at zero clearance, written three ways a CAD package exports it:
- disc_lines.dxf: 1600 LINE entities;
- disc_spline.dxf: one closed cubic SPLINE by knots and control points (a periodic uniform
  B-spline interpolating 400 points of the envelope, written with wrapped control points);
- disc_fit.dxf: one SPLINE given by 400 fit points only.
The pin ring needs no file: the case gives `pins = {...}`. The disc's lobe tips reach beyond the
circle on which the pins' flanks are tangent (sqrt(R^2 - r^2) = 19.77 mm < 20 mm), so the fluid
region between the pins is not star-shaped about the axis.

Nothing here uses gerosim: the expected values come from the closed form of the same curves.
"""
import math

ZI, E, R, r, WIDTH = 8, 1.5, 20.0, 3.0, 8.0
ZO = ZI + 1


def envelope(t):
    cx, cy = R * math.cos(t) - E * math.cos(ZO * t), R * math.sin(t) - E * math.sin(ZO * t)
    dx, dy = -R * math.sin(t) + ZO * E * math.sin(ZO * t), R * math.cos(t) - ZO * E * math.cos(ZO * t)
    length = math.hypot(dx, dy)
    return (cx - r * dy / length, cy + r * dx / length)


def resampled(n, dense=40000):
    """n points evenly spaced in arc length along the envelope."""
    pts = [envelope(2 * math.pi * i / dense) for i in range(dense)]
    s = [0.0]
    for i in range(1, dense + 1):
        a, b = pts[i - 1], pts[i % dense]
        s.append(s[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))
    out, j = [], 0
    for i in range(n):
        target = s[-1] * i / n
        while s[j + 1] < target:
            j += 1
        u = (target - s[j]) / (s[j + 1] - s[j])
        a, b = pts[j], pts[(j + 1) % dense]
        out.append((a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])))
    return out


def interpolating_control_points(q, sweeps=200):
    """Periodic uniform cubic B-spline through q: (P[i-1] + 4 P[i] + P[i+1]) / 6 = q[i]."""
    n = len(q)
    p = list(q)
    for _ in range(sweeps):  # Gauss-Seidel; the system is diagonally dominant
        for i in range(n):
            a, c = p[i - 1], p[(i + 1) % n]
            p[i] = ((6 * q[i][0] - a[0] - c[0]) / 4, (6 * q[i][1] - a[1] - c[1]) / 4)
    return p


def header():
    return "0\nSECTION\n2\nENTITIES\n"


def footer():
    return "0\nENDSEC\n0\nEOF\n"


def write_lines(path, pts):
    with open(path, "w") as out:
        out.write(header())
        for i, a in enumerate(pts):
            b = pts[(i + 1) % len(pts)]
            out.write("0\nLINE\n8\nDISC\n10\n%.6f\n20\n%.6f\n30\n0.0\n11\n%.6f\n21\n%.6f\n31\n0.0\n" % (a + b))
        out.write(footer())


def write_control_spline(path, control):
    wrapped = control + control[:3]  # a closed periodic cubic as an open uniform B-spline
    knots = list(range(len(wrapped) + 4))
    with open(path, "w") as out:
        out.write(header())
        out.write("0\nSPLINE\n8\nDISC\n70\n11\n71\n3\n72\n%d\n73\n%d\n74\n0\n" % (len(knots), len(wrapped)))
        for k in knots:
            out.write("40\n%.1f\n" % k)
        for p in wrapped:
            out.write("10\n%.6f\n20\n%.6f\n30\n0.0\n" % p)
        out.write(footer())


def write_fit_spline(path, fit):
    closed = fit + fit[:1]
    with open(path, "w") as out:
        out.write(header())
        out.write("0\nSPLINE\n8\nDISC\n70\n9\n71\n3\n72\n0\n73\n0\n74\n%d\n" % len(closed))
        for p in closed:
            out.write("11\n%.6f\n21\n%.6f\n31\n0.0\n" % p)
        out.write(footer())


def kidney(a0_deg, a1_deg, path, name):
    r_in, r_out, c = (R - E - r) + 0.5, R - 0.5, (E, 0.0)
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
        out.write("# %s kidney of PINRING89, housing frame, mm (make_pinring89.py)\n" % name)
        for p in pts:
            out.write("%.9f %.9f\n" % p)


if __name__ == "__main__":
    write_lines("disc_lines.dxf", resampled(1600))
    points = resampled(400)
    write_control_spline("disc_spline.dxf", interpolating_control_points(points))
    write_fit_spline("disc_fit.dxf", points)
    kidney(20, 160, "pinring89_suction.txt", "suction")
    kidney(200, 340, "pinring89_delivery.txt", "delivery")
