"""Writes the broken-file corpus once (kept for maintenance; the files are committed)."""
from pathlib import Path

HERE = Path(__file__).parent / "corpus"

SECTION = """[bridge.section]
E = 3.0e10
nu = 0.2
A = 2.0
Iy = 0.5
Iz = 5.0
J = 1.0
rho = 2500.0
"""


def base(bridge="spans = [10.0, 10.0, 10.0]\nelements_per_span = 4\ndamping = 0.02\n", section=SECTION,
         train='library = "hslm_a1"\n', analysis="speed_kmh = 200\n", extra=""):
    return f"[bridge]\n{bridge}\n{section}\n[train]\n{train}\n[analysis]\n{analysis}\n{extra}"


CASES = {
    "unknown_key": ("bridge.spam", "unknown key", base(bridge="spans = [10.0]\nspam = 1\n")),
    "unknown_table": ("bridgee", "unknown key", base() + "\n[bridgee]\nspans = [1.0]\n"),
    "wrong_type_string_for_int": ("bridge.elements_per_span", "integer",
                                  base(bridge='spans = [10.0]\nelements_per_span = "ten"\n')),
    "wrong_type_float_for_int": ("bridge.elements_per_span", "integer",
                                 base(bridge="spans = [10.0]\nelements_per_span = 4.0\n")),
    "wrong_type_table_for_list": ("bridge.spans", "list", base(bridge="spans = { a = 1.0 }\n")),
    "boolean_span": ("bridge.spans[0]", "boolean", base(bridge="spans = [true]\n")),
    "nan_span": ("bridge.spans[1]", "finite", base(bridge="spans = [10.0, nan]\n")),
    "missing_spans": ("bridge.spans", "missing", base(bridge="elements_per_span = 4\n")),
    "missing_section": ("bridge.section", "missing", base(section="")),
    "missing_section_key": ("bridge.section.Iy", "missing", base(section=SECTION.replace("Iy = 0.5\n", ""))),
    "missing_train": ("train", "missing", "[bridge]\nspans = [10.0]\n\n" + SECTION + "\n[analysis]\nspeed_kmh = 200\n"),
    "missing_speed": ("analysis.speed", "missing", base(analysis='method = "isi"\n')),
    "negative_span": ("bridge.spans[2]", "out of range; expected a value >= 0.001 m",
                      base(bridge="spans = [10.0, 10.0, -5.0]\n")),
    "bad_unit": ("bridge.spans[0]", "unknown unit", base(bridge='spans = ["10 furlongz"]\n')),
    "garbage_quantity": ("bridge.section.E", "not a number with a unit",
                         base(section=SECTION.replace("E = 3.0e10", 'E = "thirty GPa"'))),
    "inconsistent_unit_dimension": ("bridge.spans[1]", "is a mass; expected a length",
                                    base(bridge='spans = ["10 m", "32 kg"]\n')),
    "inconsistent_unit_kmh": ("analysis.speed_kmh", "_kmh", base(analysis='speed_kmh = "300 m/s"\n')),
    "speed_wrong_dimension": ("analysis.speed", "is a force", base(analysis='speed = "300 kN"\n')),
    "speed_unit_missing": ("analysis.speeds[1]", "has no unit", base(analysis='speeds = ["200 km/h", "250"]\n')),
    "bad_speed_range": ("analysis.speed_range_kmh.stop", "below start",
                        base(analysis="speed_range_kmh = { start = 300, stop = 200, step = 10 }\n")),
    "zero_speed_step": ("analysis.speed_range.step", "out of range",
                        base(analysis='speed_range = { start = "200 km/h", stop = "300 km/h", step = 0.0 }\n')),
    "two_speed_keys": ("analysis.speeds", "together", base(analysis='speed = "200 km/h"\nspeeds = [50.0]\n')),
    "unknown_train": ("train.library", "unknown train", base(train='library = "tgv_duplex"\n')),
    "unknown_train_in_list": ("train.library[1]", "unknown train", base(train='library = ["hslm_a1", "hslm_a11"]\n')),
    "unknown_vehicle": ("train.formation[1]", "unknown vehicle",
                        base(train='formation = ["ice3_motor", "ice3_trailr"]\n')),
    "missing_train_file": ("train.file", "does not exist", base(train='file = "no_such_train.toml"\n')),
    "two_train_sources": ("train.formation", "together",
                          base(train='library = "hslm_a1"\nformation = ["ice3_motor"]\n')),
    "unknown_spectrum": ("track.spectrum", "unknown spectrum",
                         base(extra='[track]\nspectrum = "swiss_low"\nseed = 1\n')),
    "unknown_spectrum_class": ("track.class", "unknown spectrum",
                               base(extra='[track]\nspectrum = "german"\nclass = "medium"\nseed = 1\n')),
    "missing_seed": ("track.seed", "missing", base(extra='[track]\nspectrum = "german_low"\n')),
    "seed_without_spectrum": ("track.seed", "without", base(extra="[track]\nseed = 3\n")),
    "dx_too_coarse": ("track.dx", "dx",
                      base(extra='[track]\nspectrum = "german_low"\nseed = 1\nband = [1.0, 80.0]\ndx = 2.0\n')),
    "band_bad_unit": ("track.band[1]", "is a time",
                      base(extra='[track]\nspectrum = "german_low"\nseed = 1\nband = ["2 m", "80 s"]\n')),
    "unknown_section_key": ("bridge.section.Ix", "unknown key", base(section=SECTION + "Ix = 1.0\n")),
    "section_G_and_nu": ("bridge.section.nu", "exactly one of G and nu", base(section=SECTION + "G = 1.2e10\n")),
    "negative_damping": ("bridge.damping.ratio", "out of range", base(bridge="spans = [10.0]\ndamping = -0.1\n")),
    "bad_track_type": ("bridge.track_type", "ballastless", base(bridge='spans = [10.0]\ntrack_type = "slab"\n')),
    "bearing_unknown_dof": ("bridge.bearing_stiffness.uw", "unknown key",
                            base(bridge="spans = [10.0]\nbearing_stiffness = { uw = 1e9 }\n")),
    "unstable_newmark": ("analysis.newmark.beta", "conditionally stable",
                         base(analysis="speed_kmh = 200\nnewmark = { beta = 0.1 }\n")),
    "too_many_modes": ("analysis.modes", "free DOFs",
                       base(bridge="spans = [10.0]\nelements_per_span = 2\n",
                            analysis="speed_kmh = 200\nmodes = 500\n")),
    "unknown_isi_scheme": ("analysis.isi.scheme", "iqn-ils",
                           base(analysis='speed_kmh = 200\nisi = { scheme = "newton" }\n')),
    "dt_and_rule": ("analysis.time_step", "together",
                    base(analysis='speed_kmh = 200\ndt = "1 ms"\ntime_step = { max_travel = 0.05 }\n')),
    "record_node_out_of_range": ("output.record_nodes[1]", "does not exist",
                                 base(extra="[output]\nrecord_nodes = [2, 999]\n")),
    "bad_output_format": ("output.format", "netcdf", base(extra='[output]\nformat = "csv"\n')),
    "unknown_limit": ("checks.limits.deck_accel", "unknown key", base(extra="[checks.limits]\ndeck_accel = 3.5\n")),
    "limit_wrong_dimension": ("checks.limits.deck_acceleration", "is a length",
                              base(extra='[checks.limits]\ndeck_acceleration = "3.5 m"\n')),
    "bad_code": ("checks.code", "TB10621", base(extra='[checks]\ncode = "AASHTO"\n')),
    "toml_syntax_error": ("line 5, column 1", "not valid TOML",
                          "[bridge]\nspans = [10.0, 10.0\nelements_per_span = 4\n"),
    "toml_duplicate_key": ("line 5", "not valid TOML", "[bridge]\nspans = [10.0]\nspans = [12.0]\n"),
    "name_with_slash": ("name", "without /", 'name = "runs/case1"\n' + base()),
    "missing_model_file": ("bridge.model", "does not exist",
                           base(bridge='model = "models/no_such_model.toml"\n', section="")),
    "model_and_parametric": ("bridge.spans", "not allowed together with bridge.model",
                             base(bridge='model = "models/good_frame.toml"\nspans = [10.0]\n', section="")),
    "model_unknown_section": ("elements[0].section", "unknown section",
                              base(bridge='model = "models/unknown_section.toml"\n', section="")),
    "model_bad_content": ("nodes[1]", "at least 3", base(bridge='model = "models/short_node.toml"\n', section="")),
    "model_node_out_of_range": ("supports[1].node", "does not exist",
                                base(bridge='model = "models/support_node_99.toml"\n', section="")),
    "model_track_line_leaves_mesh": ("track_lines[0].nodes[3]", "leaves the mesh",
                                     base(bridge='model = "models/track_leaves_mesh.toml"\n', section="")),
    "model_mechanism": ("(model)", "mechanism", base(bridge='model = "models/mechanism.toml"\n', section="")),
    "model_syntax_error": ("line 1, column", "not valid TOML",
                           base(bridge='model = "models/syntax_error.toml"\n', section="")),
    "model_unknown_key": ("springs[0].stiffness.uw", "unknown key",
                          base(bridge='model = "models/spring_unknown_dof.toml"\n', section="")),
}

FRAME_SECTION = SECTION.replace("[bridge.section]", "[sections.deck]")


def frame(nodes="nodes = [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [10.0, 0.0, 0.0], [15.0, 0.0, 0.0]]\n",
          elements='[[elements]]\nsection = "deck"\nchain = [0, 1, 2, 3]\n',
          supports='[[supports]]\nnode = 0\ndofs = ["ux", "uy", "uz", "rx"]\n'
                   '[[supports]]\nnode = 3\ndofs = ["uy", "uz", "rx"]\n',
          track="[[track_lines]]\nnodes = [0, 1, 2, 3]\n", extra=""):
    return f"{nodes}\n{FRAME_SECTION}\n{elements}\n{supports}\n{track}\n{extra}"


MODELS = {
    "good_frame": frame(),
    "unknown_section": frame(elements='[[elements]]\nsection = "girder"\nchain = [0, 1, 2, 3]\n'),
    "short_node": frame(nodes="nodes = [[0.0, 0.0, 0.0], [5.0, 0.0], [10.0, 0.0, 0.0], [15.0, 0.0, 0.0]]\n"),
    "support_node_99": frame(supports='[[supports]]\nnode = 0\ndofs = "all"\n[[supports]]\nnode = 99\ndofs = ["uz"]\n'),
    "track_leaves_mesh": frame(nodes="nodes = [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [10.0, 0.0, 0.0], [15.0, 0.0, 0.0], "
                                     "[20.0, 0.0, 0.0]]\n",
                               track="[[track_lines]]\nnodes = [0, 1, 2, 4]\n"),
    "mechanism": frame(supports=""),
    "syntax_error": "nodes = [[0.0, 0.0 0.0]]\n",
    "spring_unknown_dof": frame(extra="[[springs]]\nnode_i = 1\nstiffness = { uw = 1e9 }\n"),
}

if __name__ == "__main__":
    for name, (key, problem, text) in CASES.items():
        (HERE / f"{name}.toml").write_text(f"# expect: {key}\n# problem: {problem}\n{text}")
    for name, text in MODELS.items():
        (HERE / "models" / f"{name}.toml").write_text(f"# bridge model file for the scenario corpus\n{text}"
                                                       if name != "syntax_error" else text)
    print(len(CASES), "scenario files,", len(MODELS), "model files")
