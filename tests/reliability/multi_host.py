"""Many TAV instances plus Propulsion.fmu in this one process, through fmpy or libcosim.

    python multi_host.py HOST TAV_FMU PROP_FMU CONFIG_JSON WHICH

HOST: "fmpy" (TAV_FMU/PROP_FMU: extracted folders) or "libcosim" (.fmu files: libcosim wants the
file). CONFIG: {"tavs": [params, ...], "prop": params, "coupled": i, "h": step, "n": steps,
"changes": {"k": [[tav index, name, value], ...]}}: TAV `coupled` is connected to Propulsion
(TAV.mass_ratio, TAV.upsilon -> Propulsion; Propulsion.eta -> TAV.eta, exchanged once per step,
Jacobi); in fmpy the other TAVs also get the input changes listed for step k (libcosim: none).
WHICH: "all" (every instance together, stepped in an order that rotates every step) or the
index of one TAV run alone (with Propulsion if it is the coupled one).

Prints RESULT {"tav": {i: rows}, "prop": rows}: a row per step, [status, values...] in fmpy
(every non-parameter Real and the Integer outputs), the observed output values in libcosim.
"""

import json
import sys


def run_fmpy(tav_dir, prop_dir, cfg, chosen):
    from rel_harness import OK, WARNING, Instance, Model

    tav_model, prop_model = Model(tav_dir), Model(prop_dir)
    coupled = cfg["coupled"]
    insts = {}
    prop = None
    for i in chosen:  # instantiated in turn, Propulsion among them
        if i == coupled:
            prop = Instance(prop_model, name="prop")
        insts[i] = Instance(tav_model, name=f"tav{i}")
    for i, inst in insts.items():
        inst.setup(0.0)
        inst.enter()
        for name, value in cfg["tavs"][i].items():
            assert inst.set(name, value)[0] == OK, (i, name, value)
        status, msgs = inst.exit()
        assert status == OK, (i, msgs)
    if prop is not None:
        prop.setup(0.0)
        prop.enter()
        for name, value in cfg["prop"].items():
            assert prop.set(name, value)[0] == OK, (name, value)
        assert prop.exit()[0] == OK

    def row(inst, status):
        r, i = inst.reals()
        return [status] + r + i

    rows = {i: [] for i in insts}
    prop_rows = []
    live = set(insts)
    t, h = 0.0, cfg["h"]
    order = list(insts)
    for k in range(cfg["n"]):
        for i, name, value in cfg["changes"].get(str(k), []):
            if i in live and i != coupled:
                insts[i].set(name, value)
        if prop is not None and coupled in live:  # Jacobi: read all, then set all
            tav = insts[coupled]
            m, v, eta = tav.get("mass_ratio"), tav.get("upsilon"), prop.get("eta")
            prop.set("mass_ratio", m)
            prop.set("upsilon", v)
            tav.set("eta", eta)
        rot = order[k % len(order) :] + order[: k % len(order)]
        for i in rot:
            if i in live:
                if i == coupled and prop is not None:
                    status, _ = prop.do_step(t, h)
                    prop_rows.append(row(prop, status))
                status, _ = insts[i].do_step(t, h)
                rows[i].append(row(insts[i], status))
                if status not in (OK, WARNING):
                    live.discard(i)
        t += h
    for inst in insts.values():
        inst.close()
    if prop is not None:
        prop.close()
    return {"tav": rows, "prop": prop_rows}


def run_libcosim(tav_fmu, prop_fmu, cfg, chosen):
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    tav_vars = {v.name: v for v in read_model_description(tav_fmu).modelVariables}
    prop_vars = {v.name: v for v in read_model_description(prop_fmu).modelVariables}
    h_ns = round(cfg["h"] * 1e9)
    ex = CosimExecution.from_step_size(step_size=h_ns)
    coupled = cfg["coupled"]
    idx, prop_idx = {}, None
    for i in chosen:
        if i == coupled:
            prop_idx = ex.add_local_slave(CosimLocalSlave(fmu_path=prop_fmu, instance_name="prop"))
        idx[i] = ex.add_local_slave(CosimLocalSlave(fmu_path=tav_fmu, instance_name=f"tav{i}"))

    def initial(slave, variables, params):
        for name, value in params.items():
            v = variables[name]
            ok = (
                ex.real_initial_value(slave, v.valueReference, float(value))
                if v.type == "Real"
                else ex.integer_initial_value(slave, v.valueReference, int(value))
            )
            assert ok, name

    for i in chosen:
        initial(idx[i], tav_vars, cfg["tavs"][i])
    if prop_idx is not None:
        initial(prop_idx, prop_vars, cfg["prop"])
        tv, pv = tav_vars, prop_vars
        for out, inp in (("mass_ratio", "mass_ratio"), ("upsilon", "upsilon")):
            assert (
                ex.connect_real_variables(
                    idx[coupled], tv[out].valueReference, prop_idx, pv[inp].valueReference
                )
                == 0
            )
        assert (
            ex.connect_real_variables(
                prop_idx, pv["eta"].valueReference, idx[coupled], tv["eta"].valueReference
            )
            == 0
        )
    last = CosimObserver.create_last_value()
    assert ex.add_observer(last)
    t_reals = [
        v.valueReference
        for v in tav_vars.values()
        if v.causality in ("output", "input") and v.type == "Real"
    ]
    t_ints = [
        v.valueReference
        for v in tav_vars.values()
        if v.causality == "output" and v.type == "Integer"
    ]
    p_reals = [prop_vars[n].valueReference for n in ("eta", "cutoff_time", "mass_ratio", "upsilon")]
    p_ints = [prop_vars["cutoff"].valueReference]
    rows = {i: [] for i in chosen}
    prop_rows = []
    for k in range(cfg["n"]):
        assert ex.step(), f"step {k} failed: {ex.status().error_code}"
        for i in chosen:
            rows[i].append(
                list(last.last_real_values(idx[i], t_reals))
                + list(last.last_integer_values(idx[i], t_ints))
            )
        if prop_idx is not None:
            prop_rows.append(
                list(last.last_real_values(prop_idx, p_reals))
                + list(last.last_integer_values(prop_idx, p_ints))
            )
    status = ex.status()
    assert status.current_time == cfg["n"] * h_ns, status.current_time
    return {"tav": rows, "prop": prop_rows}


def main():
    host, tav, prop, cfg, which = sys.argv[1:6]
    cfg = json.loads(cfg)
    chosen = list(range(len(cfg["tavs"]))) if which == "all" else [int(which)]
    run = run_fmpy if host == "fmpy" else run_libcosim
    res = run(tav, prop, cfg, chosen)
    print("RESULT " + json.dumps(res), flush=True)


if __name__ == "__main__":
    main()
