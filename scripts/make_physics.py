"""Writes docs/physics.md from the run directories of make_physics.sh (stdout)."""
import json
import math
import os
import sys

out = sys.argv[1]


def load(d):
    p = f"{out}/{d}/summary.json"
    return json.load(open(p)) if os.path.exists(p) else None


def g(x, p=3):
    return f"{x:.{p}g}"


def err3(e):
    return f"{g(abs(e['x_e']))}, {g(abs(e['y_e']))}, {g(abs(e['theta_e']))}"


def row(label, s):
    if s is None:
        return f"| {label} | (failed to run) | | | | | |"
    return (f"| {label} | {s['status']} | {err3(s['max_abs_error_last_5s'])} | "
            f"{g(s['peak_abs_wheel_torque']['right'])}, {g(s['peak_abs_wheel_torque']['left'])} | "
            f"{g(100 * s['saturated_fraction'])} % | {g(s['final_theta_hat'][0])}, {g(s['final_theta_hat'][1])} | "
            f"{g(s['plant']['max_tilt_rad'])} |")


c = load("circle-scaled")
p = c["plant"]
print(f"""# The controller on real physics (MuJoCo)

Every number and figure on this page comes from

```sh
bash scripts/make_physics.sh
```

That script runs `nhtrack run … --plant mujoco` on the shipped model
[models/diffdrive.xml](../models/diffdrive.xml). The control loop is sampled-data: it samples
the state, computes τ̄, holds it for one period (zero-order hold), and takes one Euler step of the
estimates (19)–(20).

## The model

The model has:

- a chassis on a free joint;
- two hinge-jointed wheels (r = 0.1 m, R = 0.25 m) driven by torque motors limited to
  ±{g(p['torque_limit_n_m'])} N m;
- two frictionless casters;
- elliptic-cone contact friction and gravity;
- a 1 ms timestep with the semi-implicit Euler integrator.

Details and the MuJoCo API facts are in [mujoco_notes.md](mujoco_notes.md). The state is read the
way a robot's estimator would deliver it:

- θ is unwrapped continuously from the chassis quaternion;
- v and w are the body-frame forward speed and the yaw rate.

The wheel torques from (22) drive the two actuators. The disturbance τ̄_d is applied to the
chassis as a force along the heading plus a yaw torque.

**Effective parameters** are computed from the loaded model (`MujocoPlant::effective_params`):
M_eff = total mass + Σ I_wheel/r² and I_eff = I_z + Σ I_wheel R²/r². For the shipped model,
M_eff = {g(p['effective_mass_kg'], 6)} kg (total mass {g(p['total_mass_kg'], 6)} kg) and
I_eff = {g(p['effective_yaw_inertia_kg_m2'], 6)} kg m². The reduced model (6) with these values
matches MuJoCo's accelerations to 0.05 % (test `MujocoPlant.AccelerationsMatchTheReducedModel`).

## The five scenarios, as the paper states them

These runs use the paper's gains, disturbance and zero initial estimates, at 1 kHz.
""")
hdr = ("| run | status | max abs error last 5 s (x_e, y_e, θ_e) | peak abs(τ_r), abs(τ_l) [N m] | "
       "time saturated | final M̂ [kg], Î [kg m²] | max tilt [rad] |\n|---|---|---|---|---|---|---|")
print(hdr)
for s in ["line", "garage", "parallel", "circle", "regulation"]:
    print(row(s, load(f"{s}-paper")))
print(f"""
The paper's cases need more than this robot can give.

- The disturbance has constant parts of 10 N and 10 N m. The wheels can produce at most
  2·{g(p['torque_limit_n_m'])}/r = {g(2 * p['torque_limit_n_m'] / 0.1)} N of force, and at most
  2R·{g(p['torque_limit_n_m'])}/r = {g(2 * 0.25 * p['torque_limit_n_m'] / 0.1)} N m of yaw torque.
- Case 1 runs at 10 m/s.
- Case 2 drives at 3 m/s and turns at π/10 rad/s.

The actuators saturate for much of each run, and several runs do not converge.
""")
for n in ["line", "garage", "parallel", "circle", "regulation"]:
    x = load(n + "-paper")
    if x and x["plant"]["max_tilt_rad"] > 0.1:
        print(f"In `{n}` the chassis tilts by up to {g(x['plant']['max_tilt_rad'])} rad. The wheels spin and "
              "the robot rears up or tips over, a regime the reduced model (6) does not describe.\n")
print(f"""## Scaled variants that fit the model's limits

The scaled variants change only these settings:

- the disturbance is scaled by 1/10: (1 + 0.1 sin 3t + e^{{−t}} sin t, 1 + 0.1 cos 3t + e^{{−t²}});
- the line runs at 1 m/s;
- the garage path is driven 3× slower: 1 m/s, π/30 rad/s, then 1/3 m/s, over 60 s.

Everything else is as in the paper.
""")
print(hdr)
for s in ["line", "garage", "parallel", "circle", "regulation"]:
    print(row(s + " (scaled)", load(f"{s}-scaled")))
print("""
![circle on MuJoCo against the ideal model](figures/physics_circle.png)

![parallel parking on MuJoCo against the ideal model](figures/physics_parallel.png)

In each figure, MuJoCo is drawn against the ideal reduced model (6). Both use the same
controller, the same rate and the same torque limits. The difference between the two is the
effect of the physics:

- wheel–ground contact and slip;
- the casters;
- the wheels' reflected inertia, which makes M_eff = 10.5 kg and not 10 kg.

## What the controller learns about the body

The adaptive law is never told M or I. Its estimates after the scaled runs, against the model's
effective parameters:
""")
print("| run | duration [s] | final M̂ [kg] | M_eff [kg] | final Î [kg m²] | I_eff [kg m²] |\n|---|---|---|---|---|---|")
for d in ["line-scaled", "garage-scaled", "parallel-scaled", "circle-scaled", "regulation-scaled", "circle-long"]:
    s = load(d)
    if s:
        print(f"| {d} | {g(s['t_end'])} | {g(s['final_theta_hat'][0])} | {g(s['plant']['effective_mass_kg'])} | "
              f"{g(s['final_theta_hat'][1])} | {g(s['plant']['effective_yaw_inertia_kg_m2'], 4)} |")
print("""
The estimates do not converge to the effective parameters, and the ideal model behaves the same
way (see [results.md](results.md)). The gradient law (19) only drives the velocity error to zero.
It identifies M and I only under persistent excitation, which these references do not give once
the robot tracks them. The estimates also absorb unmodelled effects: contact slip, and the
disturbance's projection while τ̂_m is still converging.

## The effect of the control rate

The scaled circle and parallel-parking runs at three rates, on MuJoCo and on the ideal model. The
ideal model is limited to the same ±3 N m.
""")
print("| run | rate [Hz] | max abs error last 5 s (x_e, y_e, θ_e) | peak abs(τ_r), abs(τ_l) [N m] | time saturated |\n|---|---|---|---|---|")
for base in ["circle", "parallel"]:
    for plant, tag in (("MuJoCo", ""), ("ideal", "-ideal")):
        for r in (1000, 200, 50):
            s = load(f"{base}{tag}-rate-{r}")
            if s:
                print(f"| {base}, {plant} | {r} | {err3(s['max_abs_error_last_5s'])} | "
                      f"{g(s['peak_abs_wheel_torque']['right'])}, {g(s['peak_abs_wheel_torque']['left'])} | "
                      f"{g(100 * s['saturated_fraction'])} % |")
print("""
## Saturation and adaptation

When either wheel torque reaches its limit, both are clamped and the estimator rates (19)–(20)
are set to zero for that sample (`actuator_limits.freeze_adaptation_when_saturated`, default
true).

The reason: while saturated, the velocity error e reflects the actuator limit, not a wrong
Θ̂ or τ̂_m. Integrating −Γ⁻¹Yᵀe then would wind the estimates up, and they would have to unwind
after the saturation ends.

Freezing keeps the Lyapunov argument intact on the unsaturated intervals, and it needs no bounds
on the parameters. Projection would need such bounds, and the paper gives none. The test
`ActuatorLimits.ClampTheTorquesAndFreezeTheEstimates` checks both behaviours:

- with freezing, the estimates stay constant across saturated samples;
- without it, they keep moving.
""")
