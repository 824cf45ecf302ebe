"""Checks the headless-Chromium output for the sample report (tests/report/check_report.sh).

  check_report.py REPORT.html PROBE_DOM.html REPORT.png

- every <figure class="plot"> of the report's source is in the probe result, with an SVG that
  laid out to a non-zero size, whose paths have a total length > 0, and with at least one
  gnuplot data series;
- the report has no external resource (script, link, img src, url(http...));
- the PNG screenshot is a valid PNG whose pixels are not all one colour.
"""
import re
import struct
import sys
import zlib


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def png_pixels(path):
    """Decodes an 8-bit RGB/RGBA non-interlaced PNG (what Chromium writes): rows of bytes."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path} is not a PNG")
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _c, _f, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace:
                fail(f"unexpected PNG format depth {depth} type {ctype} interlace {interlace}")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + ((a + b) >> 1)) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main(report, dom, png):
    src = open(report, encoding="utf-8").read()
    names = re.findall(r'<figure class="plot" data-plot="([^"]+)"', src)
    if not names:
        fail("the report has no plots")
    for bad in (r"<script", r"<link", r"<img", r"\ssrc=", r"url\(\s*['\"]?https?:"):
        if re.search(bad, src):
            fail(f"the report is not self-contained: found {bad}")
    text = open(dom, encoding="utf-8").read()
    m = re.search(r'<pre id="result">(.*?)</pre>', text, re.S)
    if not m or m.group(1).strip() == "pending":
        fail("the probe page did not report (the report did not load?)")
    lines = m.group(1).strip().splitlines()
    print("\n".join(lines))
    if lines[0] != f"figures {len(names)}":
        fail(f"browser saw '{lines[0]}', the report has {len(names)} plots")
    seen = {}
    for ln in lines[1:]:
        f = ln.split()
        if len(f) < 3 or f[2] == "nosvg":
            fail(f"plot without SVG: {ln}")
        kv = dict(zip(f[2::2], f[3::2]))
        seen[f[1]] = kv
        if int(kv["w"]) < 100 or int(kv["h"]) < 100:
            fail(f"plot {f[1]} laid out too small: {ln}")
        if int(kv["paths"]) < 5 or int(kv["length"]) <= 0 or int(kv["series"]) < 1:
            fail(f"plot {f[1]} has no drawn content: {ln}")
    missing = [n for n in names if n not in seen]
    if missing:
        fail(f"plots not rendered: {missing}")
    w, h, bpp, rows = png_pixels(png)
    colours = set()
    nonwhite = 0
    for r in rows[::4]:
        for i in range(0, len(r), bpp * 4):
            px = r[i:i + 3]
            colours.add(px)
            if px != b"\xff\xff\xff":
                nonwhite += 1
    print(f"screenshot {w}x{h}: {len(colours)} colours, {nonwhite} non-white sampled pixels")
    if len(colours) < 8 or nonwhite < 1000:
        fail("the screenshot is (nearly) blank")
    print(f"OK: {len(names)} plots rendered; screenshot kept: {png}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
