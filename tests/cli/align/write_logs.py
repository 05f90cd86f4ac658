# Writes two logs of one drill, in two loggers' conventions, independently
# of drl: a first-order feed lag (tau 0.1 s, unit gain, zero-order hold
# on a 20 ms command) and a constant rotary speed, sampled every 20 ms.
#   field.csv: a field loop's - read at t_k, then the command computed
#     and written: row k's feed responds to the commands up to row k-1.
#     Its header is a drl field run's (ctl_feed, safe, fresh, written,
#     late_ms after the Core's columns).
#   ordinary.csv: the same rows with only t, feed_cmd, feed, rpm_cmd, rpm.
#   partial.csv: the field log's rows with ctl_feed and written but no
#     late_ms: not a drl field log's header.
import math, random, sys

out = sys.argv[1]
dt, tau, n = 0.02, 0.1, 1500
a = math.exp(-dt / tau)
rnd = random.Random(7)
levels = [900.0, 1300.0, 1800.0, 2300.0, 2700.0]
u = rnd.choice(levels)
y, rows = u, []                         # at rest on the first command
for k in range(n):
    if k and k % 40 == 0:               # a new command every 0.8 s
        u = rnd.choice(levels)
    rows.append((k * dt, u, y))         # read y, then write u
    y = a * y + (1 - a) * u             # u acts until the next read
with open(out + "/field.csv", "w") as f:
    f.write("t,depth,feed_cmd,feed,rpm_cmd,rpm,rop,prot,rn,mode,mse,"
            "ctl_feed,safe,fresh,written,late_ms\n")
    for t, u, y in rows:
        f.write("%.4f,0.1,%.3f,%.3f,100.000,100.000,nan,nan,nan,0,nan,"
                "%.3f,0,1,1,0.000\n" % (t, u, y, u))
with open(out + "/ordinary.csv", "w") as f:
    f.write("t,feed_cmd,feed,rpm_cmd,rpm\n")
    for t, u, y in rows:
        f.write("%.4f,%.3f,%.3f,100,100\n" % (t, u, y))
with open(out + "/partial.csv", "w") as f:
    f.write("t,feed_cmd,feed,rpm_cmd,rpm,ctl_feed,written\n")
    for t, u, y in rows:
        f.write("%.4f,%.3f,%.3f,100,100,%.3f,1\n" % (t, u, y, u))
