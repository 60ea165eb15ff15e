import control
import numpy as np
import sfd

c = sfd.load_config("examples/paper.json")
run = sfd.simulate(c, "type1")                       # the tools' numbers: same seed, same residuals
for name, o in run.observers.items():
    a = o.evaluation.rates
    print(f"{name:>12}: missed {100 * a.missed_rate:5.2f} %, false {100 * a.false_rate:5.2f} %")

d = sfd.design_observer(c.nominal_model(), c.dt, [20.0, 6.0], fault_band=(0.0, 1.0))
print(f"design: {d.status}, J = {d.index.J:.6f}, J/J* = {d.ratio:.7f}, rho = {d.spectral_radius:.6f}")

r = sfd.residuals(c.plant, d.gains, run.u, run.y)    # on recorded arrays: (outputs, samples)
print(f"residual of the design: {r.shape}, RMS {np.sqrt(np.mean(r[0, c.transient:] ** 2)):.5f}")

e = sfd.error_dynamics(c.nominal_model(), d.gains, c.dt)
Gf = e.fault_channel().to_control()                  # a control.StateSpace with dt = 0.01
print(f"H-inf norm of Gf: {control.norm(Gf, 'inf', method='slycot'):.6f} (python-control), "
      f"{sfd.hinf_f(e.fault_channel()).value:.6f} (sfd, certified)")
