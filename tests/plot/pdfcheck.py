#!/usr/bin/python3
"""pdfcheck.py FILE.pdf [PAGES] - a PDF is whole: its header and %%EOF,
startxref pointing at its xref table, every in-use entry pointing at its
own "N G obj", the trailer's /Size and /Root right, every stream as long
as its /Length says and every Flate stream inflating, and one page (or
PAGES).  FILE.eps: the EPS header, a bounding box and %%EOF.  Exit 0
when whole, 1 with the reason on stderr.  Standard library only: no PDF
package, so the check is ours and not the writer's."""
import re
import sys
import zlib


def fail(why):
    sys.stderr.write("%s: %s\n" % (sys.argv[1], why))
    sys.exit(1)


def check_eps(b):
    if not b.startswith(b"%!PS-Adobe-3.0 EPSF-3.0"):
        fail("no EPSF-3.0 header")
    m = re.search(rb"^%%BoundingBox: (\d+) (\d+) (\d+) (\d+)", b, re.M)
    if not m or int(m.group(3)) <= int(m.group(1)) or int(m.group(4)) <= int(m.group(2)):
        fail("no bounding box, or an empty one")
    if b"%%EOF" not in b[-64:]:
        fail("no %%EOF at the end")
    print("eps %sx%s pt" % (m.group(3).decode(), m.group(4).decode()))


def check_pdf(b, pages):
    if not re.match(rb"%PDF-1\.[0-7]", b):
        fail("no %PDF-1.x header")
    if not b.rstrip().endswith(b"%%EOF"):
        fail("no %%EOF at the end")
    m = re.search(rb"startxref\s+(\d+)\s+%%EOF\s*$", b)
    if not m:
        fail("no startxref")
    at = int(m.group(1))
    if b[at:at + 4] != b"xref":
        fail("startxref %d does not point at 'xref'" % at)
    pos = at + 4
    entries = {}
    lines = b[pos:].split(b"trailer", 1)
    if len(lines) != 2:
        fail("no trailer")
    toks = lines[0].split()
    i = 0
    while i < len(toks):
        first, count = int(toks[i]), int(toks[i + 1])
        i += 2
        for k in range(count):
            off, gen, kind = int(toks[i]), int(toks[i + 1]), toks[i + 2]
            i += 3
            entries[first + k] = (off, gen, kind)
    trailer = lines[1]
    size = re.search(rb"/Size\s+(\d+)", trailer)
    root = re.search(rb"/Root\s+(\d+)\s+(\d+)\s+R", trailer)
    if not size or int(size.group(1)) != len(entries):
        fail("/Size does not match the xref's %d entries" % len(entries))
    used = 0
    for num, (off, gen, kind) in entries.items():
        if kind != b"n":
            continue
        used += 1
        head = re.match(rb"(\d+)\s+(\d+)\s+obj", b[off:off + 32])
        if not head or int(head.group(1)) != num or int(head.group(2)) != gen:
            fail("object %d: its xref offset %d is not its 'obj'" % (num, off))
    if not root or int(root.group(1)) not in entries:
        fail("no /Root, or one not in the xref")
    roff = entries[int(root.group(1))][0]
    if b"/Catalog" not in b[roff:roff + 200]:
        fail("/Root is not a /Catalog")
    # every stream: its /Length, direct or by reference, and its filter
    nstream = 0
    for sm in re.finditer(rb"(\d+) 0 obj\s*<<(.*?)>>\s*stream\r?\n", b, re.S):
        d = sm.group(2)
        lm = re.search(rb"/Length\s+(\d+)(\s+0\s+R)?", d)
        if not lm:
            fail("object %s: a stream without /Length" % sm.group(1).decode())
        n = int(lm.group(1))
        if lm.group(2):
            ref = entries.get(n)
            if not ref:
                fail("a /Length reference to a missing object")
            vm = re.match(rb"\d+\s+0\s+obj\s*(\d+)", b[ref[0]:ref[0] + 40])
            n = int(vm.group(1))
        data = b[sm.end():sm.end() + n]
        tail = b[sm.end() + n:sm.end() + n + 12]
        if not re.match(rb"\s*endstream", tail):
            fail("object %s: the stream is not /Length %d long" % (sm.group(1).decode(), n))
        if b"/FlateDecode" in d:
            try:
                zlib.decompress(data)
            except zlib.error as e:
                fail("object %s: its Flate stream does not inflate: %s"
                     % (sm.group(1).decode(), e))
        nstream += 1
    if nstream < 1:
        fail("no content stream")
    pm = re.search(rb"/Type\s*/Pages.*?/Count\s+(\d+)", b, re.S)
    if not pm or int(pm.group(1)) != pages:
        fail("not %d page(s)" % pages)
    print("pdf %d objects, %d streams, %d page(s)" % (used, nstream, pages))


b = open(sys.argv[1], "rb").read()
if sys.argv[1].endswith(".eps"):
    check_eps(b)
else:
    check_pdf(b, int(sys.argv[2]) if len(sys.argv) > 2 else 1)
