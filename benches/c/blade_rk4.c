/*
 * The plain C RK4 of the comparison in docs/performance.md ("Time to the same answer"):
 * the paper's blade and damper (eq. 3-7, Table 1, the cosine spin-up and the phase
 * Q1 = F0 sin(EO w(t) t) of Section 3) with its undamped baseline, classical RK4 at a fixed
 * step, and the friction by return mapping, with no transition located: within a step the
 * slider offset p is frozen and each stage takes f1 = kd (y1 - y2 - p) clamped to
 * |f1| <= mu N (0 where N <= 0); after the step p is mapped back so that
 * |kd (y1 - y2 - p)| <= mu N (p = y1 - y2 where N <= 0).
 *
 * Written as a careful plain solver is: the drive (speed, acceleration, force) is evaluated
 * once per stage instant and shared by both blades, the end of one step is the start of the
 * next, and nothing is allocated.
 *
 * Built and run by benches/vs_c.sh:
 *   gcc -O3 -march=native -o blade_rk4_c benches/c/blade_rk4.c -lm
 *   ./blade_rk4_c DURATION STEP      -> prints y1(DURATION) and y1'(DURATION) in metres
 *
 * The parameters are those of config/paper.yaml (Parameters::default()).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static const double m1 = 0.5, k1 = 4.0e5, c1 = 1.0, l1 = 0.01;              /* blade */
static const double m2 = 0.059, m3 = 0.05, k2 = 8.0e5, c2 = 1.0, l2 = 0.01; /* damper */
static const double kd = 1.0e6, mu = 0.2;                                  /* contact */
static const double w0 = 600.0, tr = 3.0;                                  /* disc */
static const double f0 = 400.0, eo = 1.0;                                  /* excitation */

typedef struct {
    double w, a, q; /* disc speed, acceleration, excitation force */
} drive_t;

/* w = w0 (t/tr - sin(2 pi t/tr)/(2 pi)), a = w0 (1 - cos(2 pi t/tr))/tr during the spin-up. */
static drive_t drive(double t) {
    drive_t d;
    if (t < tr) {
        double x = 2.0 * M_PI * t / tr;
        d.w = w0 * (t / tr - sin(x) / (2.0 * M_PI));
        d.a = w0 * (1.0 - cos(x)) / tr;
    } else {
        d.w = w0;
        d.a = 0.0;
    }
    d.q = f0 * sin(eo * d.w * t);
    return d;
}

static double normal_load(const drive_t *d, double v2) {
    return m3 * (l2 * d->w * d->w - 2.0 * d->w * v2);
}

/* Rates of [y1, v1, y2, v2] with the slider offset p frozen. */
static void damped(const drive_t *d, const double *x, double p, double *k) {
    double n = normal_load(d, x[3]);
    double f = 0.0;
    if (n > 0.0) {
        double limit = mu * n;
        f = kd * (x[0] - x[2] - p);
        f = f > limit ? limit : (f < -limit ? -limit : f);
    }
    k[0] = x[1];
    k[1] = (d->q - c1 * x[1] - k1 * x[0] - f) / m1 + l1 * d->a;
    k[2] = x[3];
    k[3] = (f - c2 * x[3] - k2 * x[2]) / m2 + l2 * d->a;
}

static void undamped(const drive_t *d, const double *x, double *k) {
    k[0] = x[1];
    k[1] = (d->q - c1 * x[1] - k1 * x[0]) / m1 + l1 * d->a;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s DURATION STEP (s)\n", argv[0]);
        return 2;
    }
    double duration = atof(argv[1]), h = atof(argv[2]);
    if (!(duration > 0.0) || !(h > 0.0)) {
        fprintf(stderr, "DURATION and STEP must be positive numbers of seconds\n");
        return 2;
    }
    long steps = lround(duration / h);
    double x[4] = {0, 0, 0, 0}, u[2] = {0, 0}, p = 0.0;
    drive_t d0 = drive(0.0);
    for (long i = 0; i < steps; i++) {
        double t = i * h;
        drive_t dm = drive(t + 0.5 * h), d1 = drive(t + h);
        double k[4][4], s[4];
        damped(&d0, x, p, k[0]);
        for (int j = 0; j < 4; j++) s[j] = x[j] + 0.5 * h * k[0][j];
        damped(&dm, s, p, k[1]);
        for (int j = 0; j < 4; j++) s[j] = x[j] + 0.5 * h * k[1][j];
        damped(&dm, s, p, k[2]);
        for (int j = 0; j < 4; j++) s[j] = x[j] + h * k[2][j];
        damped(&d1, s, p, k[3]);
        for (int j = 0; j < 4; j++)
            x[j] += h / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
        /* Return mapping of the slider at the end of the step. */
        double n = normal_load(&d1, x[3]);
        double trial = kd * (x[0] - x[2] - p);
        if (n <= 0.0)
            p = x[0] - x[2];
        else if (fabs(trial) > mu * n)
            p = x[0] - x[2] - copysign(mu * n, trial) / kd;
        double q[4][2], v[2];
        undamped(&d0, u, q[0]);
        v[0] = u[0] + 0.5 * h * q[0][0], v[1] = u[1] + 0.5 * h * q[0][1];
        undamped(&dm, v, q[1]);
        v[0] = u[0] + 0.5 * h * q[1][0], v[1] = u[1] + 0.5 * h * q[1][1];
        undamped(&dm, v, q[2]);
        v[0] = u[0] + h * q[2][0], v[1] = u[1] + h * q[2][1];
        undamped(&d1, v, q[3]);
        for (int j = 0; j < 2; j++)
            u[j] += h / 6.0 * (q[0][j] + 2.0 * q[1][j] + 2.0 * q[2][j] + q[3][j]);
        d0 = d1;
    }
    printf("%.12e %.12e\n", x[0], u[0]);
    return 0;
}
