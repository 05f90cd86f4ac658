# fit_layers.py - writes fit_layers.csv: 600 ft drilled a foot a row
# through three layers of known laws (R = a1 W^a2 N^a3, lognormal noise;
# Prot = a6 W^a7 + 325 + 1.8443 N), W and N wandering about their set
# points; the golden fit tests read it.  /usr/bin/python3 fit_layers.py
import numpy as np
rng = np.random.default_rng(14)
tops = [0, 200, 420]
law = [(0.02, 0.9, 0.8, 14, 0.66), (0.15, 0.7, 0.8, 20, 0.60), (0.004, 1.0, 0.9, 9, 0.72)]
uw = un = 0.0
with open("fit_layers.csv", "w") as f:
    f.write("depth,feed,rpm,rop,prot\n")
    for d in range(600):
        l = sum(d >= t for t in tops) - 1
        uw = 0.9 * uw + 0.44 * rng.normal()
        un = 0.9 * un + 0.44 * rng.normal()
        w, n = 2000 * np.exp(0.25 * uw), 100 * np.exp(0.2 * un)
        a1, a2, a3, a6, a7 = law[l]
        r = a1 * w**a2 * n**a3 * np.exp(0.1 * rng.normal())
        p = a6 * w**a7 * np.exp(0.03 * rng.normal()) + 325 + 1.8443 * n
        f.write(f"{d},{w:.1f},{n:.2f},{r:.3f},{p:.1f}\n")
