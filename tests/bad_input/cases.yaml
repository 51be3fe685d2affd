# The bad-input corpus: every case must be refused with exit code 2, exactly one line on stderr, no
# traceback, the given key (a substring) named in that line, nothing on disk changed and no new
# folder. Run by tests/bad_input/test_corpus.py, each case in its own empty folder (the command's
# working directory, so its default run folders would land there).
#
#   id:    a name for the case
#   prog:  the console script (cerebellum-lab, -network, -paper, -grade-dm, -report, -replay)
#   args:  its arguments; {name} is replaced by the path of the file or folder `make` made as name
#   make:  files to make first, {name: maker} (makers in tests/bad_input/makers.py)
#   key:   what the one line must name
#
# Categories: run folders (data loss), types and ranges, geometry, resources, files, filesystem,
# sweeps, argument errors.

# --- run folders: never reused, never overwritten -----------------------------------------------
- {id: run_dir_earlier_run, prog: cerebellum-lab, make: {old: earlier_run}, args: ["hydra.run.dir={old}"], key: hydra.run.dir}
- {id: network_run_dir_earlier_run, prog: cerebellum-lab-network, make: {old: earlier_run}, args: ["hydra.run.dir={old}"], key: hydra.run.dir}
- {id: run_dir_is_a_file, prog: cerebellum-lab, make: {f: text_file}, args: ["hydra.run.dir={f}"], key: hydra.run.dir}
- {id: run_dir_under_a_file, prog: cerebellum-lab, make: {f: text_file}, args: ["hydra.run.dir={f}/run"], key: hydra.run.dir}
- {id: network_run_dir_under_a_file, prog: cerebellum-lab-network, make: {f: text_file}, args: ["hydra.run.dir={f}/run"], key: hydra.run.dir}
- {id: run_dir_unwritable, prog: cerebellum-lab, args: ["hydra.run.dir=/sys/cerebellum_lab_run"], key: hydra.run.dir}
- {id: network_run_dir_unwritable, prog: cerebellum-lab-network, args: ["hydra.run.dir=/sys/cerebellum_lab_run"], key: hydra.run.dir}
- {id: sweep_dir_earlier_sweep, prog: cerebellum-lab, make: {old: earlier_sweep}, args: ["-m", "seed=0,1", "hydra.sweep.dir={old}"], key: hydra.sweep.dir}
- {id: sweep_dir_under_a_file, prog: cerebellum-lab, make: {f: text_file}, args: ["-m", "seed=0,1", "hydra.sweep.dir={f}/sweep"], key: hydra.sweep.dir}
- {id: run_dir_with_quote, prog: cerebellum-lab, args: ["hydra.run.dir='it''s'"], key: hydra.run.dir}
- {id: paper_out_earlier_run, prog: cerebellum-lab-paper, make: {old: earlier_run}, args: ["--out", "{old}"], key: "--out"}
- {id: paper_out_is_a_file, prog: cerebellum-lab-paper, make: {f: text_file}, args: ["--out", "{f}"], key: "--out"}
- {id: grade_out_is_a_file, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint, f: text_file}, args: ["{c}", "--out", "{f}"], key: "--out"}
- {id: grade_out_under_a_file, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint, f: text_file}, args: ["{c}", "--out", "{f}/grades"], key: "--out"}
- {id: grade_out_unwritable, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--out", "/sys/cerebellum_lab_grades"], key: "--out"}
- {id: report_out_is_a_file, prog: cerebellum-lab-report, make: {run: paper_run, f: text_file}, args: ["{run}", "--out", "{f}"], key: "--out"}
- {id: replay_out_folder_missing, prog: cerebellum-lab-replay, make: {c: nemo_case}, args: ["{c}", "--out", "nowhere/result.npz"], key: "nowhere"}

# --- types and ranges ------------------------------------------------------------------------------
- {id: seed_text, prog: cerebellum-lab, args: [seed=abc], key: seed}
- {id: seed_fraction, prog: cerebellum-lab, args: [seed=1.5], key: seed}
- {id: seed_negative, prog: cerebellum-lab, args: [seed=-1], key: seed}
- {id: seed_null, prog: cerebellum-lab, args: [seed=null], key: seed}
- {id: seed_bool, prog: cerebellum-lab, args: [seed=true], key: seed}
- {id: network_seed_text, prog: cerebellum-lab-network, args: [seed=abc], key: seed}
- {id: camera_delay_fraction, prog: cerebellum-lab, args: [robot.camera.delay=1.5], key: robot.camera.delay}
- {id: camera_delay_negative, prog: cerebellum-lab, args: [robot.camera.delay=-1], key: robot.camera.delay}
- {id: camera_delay_text, prog: cerebellum-lab, args: [robot.camera.delay=abc], key: robot.camera.delay}
- {id: encoder_delay_negative, prog: cerebellum-lab, args: [robot.encoder.delay=-2], key: robot.encoder.delay}
- {id: task_renamed_to_another, prog: cerebellum-lab, args: [task=contour, task.name=radial], key: "task.name=radial: lacks the radial task's keys"}
- {id: camera_delay_periods_fraction, prog: cerebellum-lab, args: [robot.camera.delay_periods=1.5], key: robot.camera.delay_periods}
- {id: camera_delay_periods_negative, prog: cerebellum-lab, args: [robot.camera.delay_periods=-1], key: robot.camera.delay_periods}
- {id: camera_delay_both_names_differ, prog: cerebellum-lab, args: [robot.camera.delay=4, robot.camera.delay_periods=5], key: "robot.camera.delay: is the old name of robot.camera.delay_periods, which is given too"}
- {id: smith_delay_periods_negative, prog: cerebellum-lab, args: [controller=smith, controller.delay_periods=-1], key: controller.delay_periods}
- {id: control_period_zero, prog: cerebellum-lab, args: [robot.control_period=0], key: robot.control_period}
- {id: control_period_nan, prog: cerebellum-lab, args: [robot.control_period=nan], key: robot.control_period}
- {id: speed_limit_inf, prog: cerebellum-lab, args: [robot.speed_limit=inf], key: robot.speed_limit}
- {id: lag_negative, prog: cerebellum-lab, args: [robot.lag_time_constant=-1], key: robot.lag_time_constant}
- {id: margin_nan, prog: cerebellum-lab, args: [robot.workspace_margin_deg=nan], key: robot.workspace_margin_deg}
- {id: shoulder_range_reversed, prog: cerebellum-lab, args: ["robot.shoulder_range_deg=[0,-10]"], key: robot.shoulder_range_deg}
- {id: elbow_range_beyond_urdf, prog: cerebellum-lab, args: ["robot.elbow_range_deg=[0,400]"], key: robot.elbow_range_deg}
- {id: elbow_range_one_value, prog: cerebellum-lab, args: ["robot.elbow_range_deg=[60]"], key: robot.elbow_range_deg}
- {id: locked_posture_extra_joint, prog: cerebellum-lab, args: ["+robot.locked_posture_deg.elbow_joint=3"], key: robot.locked_posture_deg}
- {id: camera_width_zero, prog: cerebellum-lab, args: [robot.camera.width=0], key: robot.camera.width}
- {id: camera_focal_negative, prog: cerebellum-lab, args: [robot.camera.focal_px=-5], key: robot.camera.focal_px}
- {id: camera_noise_negative, prog: cerebellum-lab, args: [robot.camera.noise_px=-1], key: robot.camera.noise_px}
- {id: camera_view_centre_one_value, prog: cerebellum-lab, args: ["robot.camera.view_center=[1]"], key: robot.camera.view_center}
- {id: camera_too_close, prog: cerebellum-lab, args: [robot.camera.distance=0.01], key: robot.camera}
- {id: speed_inf, prog: cerebellum-lab, args: [task.speed=inf], key: task.speed}
- {id: speed_zero, prog: cerebellum-lab, args: [task.speed=0], key: task.speed}
- {id: speed_negative, prog: cerebellum-lab, args: [task.speed=-1], key: task.speed}
- {id: speed_text, prog: cerebellum-lab, args: [task.speed=fast], key: task.speed}
- {id: tolerance_zero, prog: cerebellum-lab, args: [task.tolerance=0], key: task.tolerance}
- {id: timeout_nan, prog: cerebellum-lab, args: [task.timeout_s=nan], key: task.timeout_s}
- {id: radius_zero, prog: cerebellum-lab, args: [task.radius=0], key: task.radius}
- {id: n_targets_zero, prog: cerebellum-lab, args: [task.n_targets=0], key: task.n_targets}
- {id: n_targets_fraction, prog: cerebellum-lab, args: [task.n_targets=1.5], key: task.n_targets}
- {id: n_targets_exponent, prog: cerebellum-lab, args: [task.n_targets=1e9], key: task.n_targets}
- {id: repetitions_zero, prog: cerebellum-lab, args: [task.repetitions=0], key: task.repetitions}
- {id: order_unknown, prog: cerebellum-lab, args: [task.order=sideways], key: task.order}
- {id: return_mode_unknown, prog: cerebellum-lab, args: [task.return_mode=fly], key: task.return_mode}
- {id: rotation_too_large, prog: cerebellum-lab, args: [task.rotation_deg=1000], key: task.rotation_deg}
- {id: centre_one_value, prog: cerebellum-lab, args: ["task.center=[0.3]"], key: task.center}
- {id: unknown_key_added, prog: cerebellum-lab, args: [+task.nonexistent_key=1], key: task.nonexistent_key}
- {id: unknown_key_force_added, prog: cerebellum-lab, args: [++task.typo=1], key: task.typo}
- {id: unknown_key_not_added, prog: cerebellum-lab, args: [task.nonexistent_key=1], key: task.nonexistent_key}
- {id: unknown_camera_key_added, prog: cerebellum-lab, args: [+robot.camera.zoom=2], key: robot.camera.zoom}
- {id: unknown_top_key_added, prog: cerebellum-lab, args: [+sed=1], key: sed}
- {id: network_unknown_key_added, prog: cerebellum-lab-network, args: [+network.populations.PC.gain=2], key: network.populations.PC}
- {id: network_unknown_top_key_added, prog: cerebellum-lab-network, args: [+iteration=2], key: iteration}
- {id: contour_one_point, prog: cerebellum-lab, args: [task=contour, task.n_points=1], key: task.n_points}
- {id: contour_negative_radius, prog: cerebellum-lab, args: [task=contour, task.radius=-0.1], key: task.radius}
- {id: contour_negative_filter, prog: cerebellum-lab, args: [task=contour, task.filter_time_constant=-1], key: task.filter_time_constant}
- {id: random_max_distance_zero, prog: cerebellum-lab, args: [task=random, task.max_distance=0], key: task.max_distance}
- {id: random_min_above_max, prog: cerebellum-lab, args: [task=random, task.min_distance=0.3, task.max_distance=0.2], key: task.min_distance}
- {id: random_target_set_negative, prog: cerebellum-lab, args: [task=random, task.target_set=-1], key: task.target_set}
- {id: random_region_radius_negative, prog: cerebellum-lab, args: [task=random, task.region.radius=-1], key: task.region.radius}
- {id: task_unknown, prog: cerebellum-lab, args: [task=sideways], key: task}
- {id: controller_unknown, prog: cerebellum-lab, args: [controller=magic], key: controller}
- {id: controller_schema_entry, prog: cerebellum-lab, args: [controller=dm_schema], key: controller}
- {id: robot_unknown, prog: cerebellum-lab, args: [robot=ur5], key: robot}
- {id: experiment_unknown, prog: cerebellum-lab, args: [experiment=nonexistent], key: experiment}
- {id: job_unknown, prog: cerebellum-lab, args: [job=fly], key: job}
- {id: coarse_rotation_too_large, prog: cerebellum-lab, args: [controller=coarse, controller.rotation_amplitude_deg=95], key: controller.rotation_amplitude_deg}
- {id: coarse_gain_too_large, prog: cerebellum-lab, args: [controller=coarse, controller.gain_amplitude=1.5], key: controller.gain_amplitude}
- {id: figures_not_bool, prog: cerebellum-lab, args: [figures=maybe], key: figures}
- {id: recording_spikes_unknown, prog: cerebellum-lab, args: [recording.spikes=binary], key: recording.spikes}
- {id: paper_recording_spikes_unknown, prog: cerebellum-lab-paper, args: [recording.spikes=JSON], key: recording.spikes}
# --- engine threads: a count the machine cannot give, or a word for one
- {id: engine_threads_zero, prog: cerebellum-lab, args: [engine.threads=0], key: engine.threads}
- {id: engine_threads_word, prog: cerebellum-lab, args: [engine.threads=all], key: engine.threads}
- {id: engine_threads_too_many, prog: cerebellum-lab, args: [engine.threads=4096], key: engine.threads}
- {id: engine_threads_fraction, prog: cerebellum-lab, args: [engine.threads=1.5], key: engine.threads}
- {id: engine_cores_zero, prog: cerebellum-lab, args: [engine.cores=0], key: engine.cores}
- {id: engine_auto_min_neurons_zero, prog: cerebellum-lab, args: [engine.auto_min_neurons=0], key: engine.auto_min_neurons}
- {id: engine_unknown_key, prog: cerebellum-lab, args: [+engine.thread=2], key: engine}
- {id: network_engine_threads_zero, prog: cerebellum-lab-network, args: [engine.threads=0], key: engine.threads}
- {id: paper_engine_threads_too_many, prog: cerebellum-lab-paper, args: [engine.threads=4096], key: engine.threads}
# --- the DM inside the paper experiments (paper_dm=paper|best)
- {id: paper_dm_unknown, prog: cerebellum-lab, args: [paper_dm=bestt], key: paper_dm}
- {id: paper_dm_without_a_cerebellum, prog: cerebellum-lab, args: [paper_dm=best], key: paper_dm}
- {id: paper_random_region_set_twice, prog: cerebellum-lab-paper, args: ["--only", "random_reach", task.region.radius=0.1], key: task.region}
- {id: paper_targets_in_dm_region_word, prog: cerebellum-lab, args: [experiment=paper/random_reach, paper.targets_in_dm_region=yes], key: paper.targets_in_dm_region}
- {id: replay_threads_too_many, prog: cerebellum-lab-replay, make: {c: nemo_case}, args: ["{c}", "--out", "result.npz", "--threads", "4096"], key: "--threads"}

- {id: limits_memory_negative, prog: cerebellum-lab, args: [limits.memory_gb=-1], key: limits.memory_gb}
- {id: limits_hours_zero, prog: cerebellum-lab, args: [limits.max_hours=0], key: limits.max_hours}
- {id: limits_memory_text, prog: cerebellum-lab, args: [limits.memory_gb=abc], key: limits.memory_gb}
- {id: dm_network_negative_size, prog: cerebellum-lab, args: [controller=dm, controller.network.populations.TS.assembly_size=-1], key: controller.network.populations.TS}
- {id: cb_network_zero_gc, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.network.populations.GC.assembly_size=0], key: controller.cb.network.populations.GC}
- {id: paper_training_negative, prog: cerebellum-lab, args: [experiment=paper/radial, paper.training_iterations=-1], key: paper.training_iterations}
- {id: paper_held_out_unknown, prog: cerebellum-lab, args: [experiment=paper/radial, +paper.held_out.nonexistent=1], key: paper.held_out}
- {id: paper_held_out_wrong_kind, prog: cerebellum-lab, args: [experiment=paper/radial, paper.held_out.rotation_deg=abc], key: paper.held_out.rotation_deg}
- {id: paper_baseline_unknown, prog: cerebellum-lab, args: [experiment=paper/radial, "paper.baselines=[magic]"], key: paper.baselines}
- {id: paper_probe_zero_states, prog: cerebellum-lab, args: [experiment=paper/radial, paper.probe.n_states=0], key: paper.probe.n_states}
- {id: paper_probe_perturbation, prog: cerebellum-lab, args: [experiment=paper/radial, paper.probe.perturbation=5], key: paper.probe.perturbation}
- {id: paper_wrong_controller, prog: cerebellum-lab, args: [experiment=paper/radial, controller=jacobian], key: controller}
- {id: babbling_grid_one, prog: cerebellum-lab, args: [experiment=dm_babbling, babbling_job.grid=1], key: babbling_job.grid}
- {id: babbling_directions_zero, prog: cerebellum-lab, args: [experiment=dm_babbling, babbling_job.directions=0], key: babbling_job.directions}
- {id: babbling_grade_at_text, prog: cerebellum-lab, args: [experiment=dm_babbling, "babbling_job.grade_at=[abc]"], key: babbling_job.grade_at}
- {id: babbling_iterations_zero, prog: cerebellum-lab, args: [experiment=dm_babbling, controller.babbling.iterations=0], key: controller.babbling.iterations}
- {id: babbling_grade_speed_zero, prog: cerebellum-lab, args: [experiment=dm_babbling, babbling_job.grade_speed=0], key: babbling_job.grade_speed}
- {id: network_iterations_zero, prog: cerebellum-lab-network, args: [iterations=0], key: iterations}
- {id: network_steps_zero, prog: cerebellum-lab-network, args: [steps_per_iteration=0], key: steps_per_iteration}
- {id: network_p_active_above_one, prog: cerebellum-lab-network, args: [stimulus.forced_rate.IO.p_active=2], key: stimulus.forced_rate.IO.p_active}
- {id: network_rate_negative, prog: cerebellum-lab-network, args: [stimulus.forced_rate.IO.rate_hz=-5], key: stimulus.forced_rate.IO.rate_hz}
- {id: network_noise_negative, prog: cerebellum-lab-network, args: [stimulus.noise_std=-1], key: stimulus.noise_std}
- {id: network_stimulus_unknown_population, prog: cerebellum-lab-network, args: ["+stimulus.gaussian.XX={amplitude: 1, width: 1}"], key: stimulus.gaussian.XX}
- {id: network_delay_too_long, prog: cerebellum-lab-network, args: [network.projections.MF_GC.delay=1000], key: network.projections.MF_GC}
- {id: network_connector_unknown, prog: cerebellum-lab-network, args: [network.projections.MF_GC.connector.type=Magic], key: network.projections.MF_GC}
- {id: network_neuron_nan, prog: cerebellum-lab-network, args: [network.populations.PC.neuron.a=nan], key: network.populations.PC}
- {id: network_neuron_model_unknown, prog: cerebellum-lab-network, args: [network.populations.GC.neuron.model=hodgkin_huxley], key: "network.populations.GC.neuron.model: unknown neuron model"}
- {id: network_lif_tau_zero, prog: cerebellum-lab-network, args: [network.populations.GC.neuron.a=null, network.populations.GC.neuron.b=null, network.populations.GC.neuron.c=null, network.populations.GC.neuron.d=null, network.populations.GC.neuron.model=lif, network.populations.GC.neuron.v_rest=-65, network.populations.GC.neuron.v_reset=-65, network.populations.GC.neuron.v_threshold=-50, network.populations.GC.neuron.R=1, network.populations.GC.neuron.tau_m=0, network.populations.GC.neuron.t_ref=2], key: "network.populations.GC.neuron.tau_m"}
- {id: network_lif_t_ref_fraction, prog: cerebellum-lab-network, args: [network.populations.GC.neuron.a=null, network.populations.GC.neuron.b=null, network.populations.GC.neuron.c=null, network.populations.GC.neuron.d=null, network.populations.GC.neuron.model=lif, network.populations.GC.neuron.v_rest=-65, network.populations.GC.neuron.v_reset=-65, network.populations.GC.neuron.v_threshold=-50, network.populations.GC.neuron.R=1, network.populations.GC.neuron.tau_m=10, network.populations.GC.neuron.t_ref=1.5], key: "network.populations.GC.neuron.t_ref"}
- {id: network_lif_given_izhikevich_keys, prog: cerebellum-lab-network, args: [network.populations.GC.neuron.model=lif, network.populations.GC.neuron.tau_m=10, network.populations.GC.neuron.v_rest=-65, network.populations.GC.neuron.v_reset=-65, network.populations.GC.neuron.v_threshold=-50, network.populations.GC.neuron.R=1, network.populations.GC.neuron.t_ref=2], key: "network.populations.GC.neuron.a: is a parameter of izhikevich"}
- {id: network_neuron_key_of_no_model, prog: cerebellum-lab-network, args: [network.populations.GC.neuron.tau=10], key: "tau"}

# --- geometry: impossible tasks ---------------------------------------------------------------------
- {id: radial_centre_outside, prog: cerebellum-lab, args: ["task.center=[5,5]"], key: task.center}
- {id: radial_star_too_big, prog: cerebellum-lab, args: [task.radius=0.5], key: task.center}
- {id: contour_too_big, prog: cerebellum-lab, args: [task=contour, task.radius=5], key: task.center}
- {id: random_targets_unreachable, prog: cerebellum-lab, args: [task=random, task.min_distance=0.5, task.max_distance=0.9], key: task.min_distance}
- {id: random_start_outside, prog: cerebellum-lab, args: [task=random, "task.start=[9,9]"], key: task.start}
- {id: paper_held_out_outside, prog: cerebellum-lab, args: [experiment=paper/contour, "+paper.held_out.center=[5,5]"], key: task.center}

# --- resources: refused up front, not after minutes of allocation ----------------------------------
- {id: camera_delay_huge, prog: cerebellum-lab, args: [robot.camera.delay=1000000000], key: robot.camera.delay_periods=1000000000}  # the old name on the command line is renamed first
- {id: camera_delay_periods_huge, prog: cerebellum-lab, args: [robot.camera.delay_periods=1000000000], key: robot.camera.delay_periods=}
- {id: radial_targets_huge, prog: cerebellum-lab, args: [task.n_targets=1000000000], key: task.n_targets}
- {id: radial_repetitions_huge, prog: cerebellum-lab, args: [task.repetitions=1000000000], key: task.repetitions}
- {id: random_targets_huge, prog: cerebellum-lab, args: [task=random, task.n_targets=1000000000], key: task.n_targets}
- {id: contour_points_huge, prog: cerebellum-lab, args: [task=contour, task.n_points=1000000000], key: task.n_points}
- {id: timeout_huge, prog: cerebellum-lab, args: [task.timeout_s=1e12], key: task.n_targets}
- {id: cb_gc_huge, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.network.populations.GC.assembly_size=1000000000], key: controller.cb.network.populations.GC.assembly_size}
- {id: network_gc_huge, prog: cerebellum-lab-network, args: [network.populations.GC.assembly_size=1000000000], key: network.populations.GC.assembly_size}
- {id: network_prob_huge, prog: cerebellum-lab-network, args: [network.populations.GC.assembly_size=20000000, "network.projections.MF_GC.connector={type: Prob, p: 0.001}"], key: network.populations.GC.assembly_size}
- {id: network_iterations_forever, prog: cerebellum-lab-network, args: [iterations=1000000000], key: iterations}
- {id: memory_limit_tiny, prog: cerebellum-lab, args: [limits.memory_gb=0.000001], key: limits.memory_gb}
- {id: hours_limit_tiny, prog: cerebellum-lab, args: [limits.max_hours=0.0000001], key: limits.max_hours}
- {id: babbling_forever, prog: cerebellum-lab, args: [experiment=dm_babbling, controller.babbling.iterations=100000000000], key: controller.babbling.iterations}
- {id: grade_crafted_huge_network, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_huge_network}, args: ["{c}"], key: meta.controller.network}

# --- files: every reader checks format, keys, dtypes and shapes -------------------------------------
- {id: network_yaml_syntax_error, prog: cerebellum-lab-network, make: {cfg: user_configs}, args: ["--config-dir", "{cfg}", network=broken], key: broken.yaml}
- {id: network_yaml_duplicate_key, prog: cerebellum-lab-network, make: {cfg: user_configs}, args: ["--config-dir", "{cfg}", network=duplicate], key: duplicate.yaml}
- {id: network_yaml_python_tag, prog: cerebellum-lab-network, make: {cfg: user_configs}, args: ["--config-dir", "{cfg}", network=python_tag], key: python_tag.yaml}
- {id: task_yaml_syntax_error, prog: cerebellum-lab, make: {cfg: user_configs}, args: ["--config-dir", "{cfg}", task=broken], key: broken.yaml}
- {id: grade_missing_file, prog: cerebellum-lab-grade-dm, args: [nothing.npz], key: nothing.npz}
- {id: grade_npy_named_npz, prog: cerebellum-lab-grade-dm, make: {c: npy_named_npz}, args: ["{c}"], key: "{c}"}
- {id: grade_truncated, prog: cerebellum-lab-grade-dm, make: {c: truncated_checkpoint}, args: ["{c}"], key: "{c}"}
- {id: grade_text_file, prog: cerebellum-lab-grade-dm, make: {c: text_file}, args: ["{c}"], key: "{c}"}
- {id: grade_other_format, prog: cerebellum-lab-grade-dm, make: {c: other_format_checkpoint}, args: ["{c}"], key: format}
- {id: grade_wrong_weight_shape, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_wrong_shape}, args: ["{c}"], key: weights}
- {id: grade_meta_not_json, prog: cerebellum-lab-grade-dm, make: {c: checkpoint_bad_meta}, args: ["{c}"], key: meta}
- {id: grade_object_array, prog: cerebellum-lab-grade-dm, make: {c: checkpoint_object_array}, args: ["{c}"], key: "{c}"}
- {id: resume_text_file, prog: cerebellum-lab, make: {c: text_file}, args: [experiment=dm_babbling, "babbling_job.resume={c}"], key: "{c}"}
- {id: resume_missing, prog: cerebellum-lab, args: [experiment=dm_babbling, babbling_job.resume=nothing.npz], key: babbling_job.resume}
- {id: resume_other_config, prog: cerebellum-lab, make: {c: other_config_checkpoint}, args: [experiment=dm_babbling, controller.babbling.iterations=5, "babbling_job.grade_at=[5]", "babbling_job.resume={c}"], key: "{c}"}
- {id: dm_checkpoint_npy, prog: cerebellum-lab, make: {c: npy_named_npz}, args: [controller=dm, "controller.checkpoint={c}"], key: "{c}"}
- {id: dm_checkpoint_missing, prog: cerebellum-lab, args: [controller=dm, controller.checkpoint=nothing.npz], key: controller.checkpoint}
- {id: report_garbage_mcap, prog: cerebellum-lab-report, make: {run: paper_run_garbage_mcap}, args: ["{run}", "--out", "report"], key: log.mcap}
- {id: report_not_a_run, prog: cerebellum-lab-report, make: {run: empty_folder}, args: ["{run}", "--out", "report"], key: "{run}"}
- {id: report_garbage_summary, prog: cerebellum-lab-report, make: {run: paper_run_garbage_summary}, args: ["{run}", "--out", "report"], key: summary.json}
- {id: report_rasters_outside, prog: cerebellum-lab-report, make: {run: paper_run_rasters_outside}, args: ["{run}", "--out", "report"], key: dcn_rasters}
- {id: report_missing_folder, prog: cerebellum-lab-report, args: [nowhere, "--out", "report"], key: nowhere}
- {id: replay_npy_named_npz, prog: cerebellum-lab-replay, make: {c: npy_named_npz}, args: ["{c}", "--out", "result.npz"], key: "{c}"}
- {id: replay_truncated, prog: cerebellum-lab-replay, make: {c: truncated_nemo_case}, args: ["{c}", "--out", "result.npz"], key: "{c}"}
- {id: replay_missing_keys, prog: cerebellum-lab-replay, make: {c: nemo_case_missing_keys}, args: ["{c}", "--out", "result.npz"], key: "'a'"}
- {id: replay_missing_case, prog: cerebellum-lab-replay, args: [nothing.npz, "--out", "result.npz"], key: nothing.npz}

# --- sweeps: a bad value anywhere refuses the whole sweep before any job starts --------------------
- {id: sweep_bad_seed, prog: cerebellum-lab, args: ["-m", "seed=0,abc"], key: seed}
- {id: sweep_bad_speed, prog: cerebellum-lab, args: ["-m", "task.speed=0.02,inf"], key: task.speed}
- {id: sweep_huge_delay, prog: cerebellum-lab, args: ["-m", "robot.camera.delay=0,1000000000"], key: robot.camera.delay}
- {id: sweep_bad_task, prog: cerebellum-lab, args: ["-m", "task=radial,sideways"], key: task}
- {id: sweep_bad_geometry, prog: cerebellum-lab, args: ["-m", "task.radius=0.05,0.5"], key: task.center}
- {id: sweep_without_multirun, prog: cerebellum-lab, args: ["seed=0,1"], key: seed}
- {id: network_sweep_bad_seed, prog: cerebellum-lab-network, args: ["-m", "seed=0,-1"], key: seed}
- {id: experiment_sweep_bad_value, prog: cerebellum-lab, args: ["-m", experiment=classical_table, task.speed=-1], key: task.speed}
- {id: paper_bad_override, prog: cerebellum-lab-paper, args: [task.speed=inf], key: task.speed}
- {id: paper_unknown_key, prog: cerebellum-lab-paper, args: [+task.typo=1], key: task.typo}
- {id: paper_seed_text, prog: cerebellum-lab-paper, args: [seed=abc], key: seed}

# --- argument errors: one line, like the rest -------------------------------------------------------
- {id: replay_no_out, prog: cerebellum-lab-replay, make: {c: nemo_case}, args: ["{c}"], key: "--out"}
- {id: replay_no_arguments, prog: cerebellum-lab-replay, args: [], key: case}
- {id: grade_no_arguments, prog: cerebellum-lab-grade-dm, args: [], key: checkpoint}
- {id: grade_checkpoint_and_curve, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--curve", "curves"], key: checkpoint}
- {id: grade_margin_negative, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--margin-deg=-1"], key: "--margin-deg"}
- {id: grade_margin_too_big, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--margin-deg", "50"], key: "--margin-deg"}
- {id: grade_curve_unknown_schedule, prog: cerebellum-lab-grade-dm, args: ["--curve", "curves", "--babbling", "spiral"], key: "--babbling"}
- {id: grade_curve_unknown_form, prog: cerebellum-lab-grade-dm, args: ["--curve", "curves", "--forms", "nothing"], key: "nothing"}
- {id: grade_curve_out_is_a_file, prog: cerebellum-lab-grade-dm, make: {f: text_file}, args: ["--curve", "{f}"], key: "--curve"}
- {id: grade_curve_repeated_seed, prog: cerebellum-lab-grade-dm, args: ["--curve", "curves", "--seeds", "1", "1"], key: "--seeds"}
- {id: grade_grid_one, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--grid", "1"], key: "--grid"}
- {id: grade_grid_text, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--grid", "many"], key: "--grid"}
- {id: grade_directions_zero, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--directions", "0"], key: "--directions"}
- {id: grade_speed_negative, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--speed=-1"], key: "--speed"}
- {id: grade_speed_nan, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--speed", "nan"], key: "--speed"}
- {id: grade_memory_limit_zero, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--memory-gb", "0"], key: "--memory-gb"}
- {id: paper_jobs_zero, prog: cerebellum-lab-paper, args: ["--jobs", "0"], key: "--jobs"}
- {id: paper_seeds_zero, prog: cerebellum-lab-paper, args: ["--seeds", "0"], key: "--seeds"}
- {id: paper_seeds_text, prog: cerebellum-lab-paper, args: ["--seeds", "abc"], key: "--seeds"}
- {id: paper_only_unknown, prog: cerebellum-lab-paper, args: ["--only", "juggling"], key: "--only"}
- {id: paper_unknown_option, prog: cerebellum-lab-paper, args: ["--fast"], key: "--fast"}
- {id: report_no_arguments, prog: cerebellum-lab-report, args: [], key: RUN_DIR}

# --- found by an independent review (a second corpus of 172 cases, not kept here) -------------------
- {id: paper_snapshot_beyond_rounds, prog: cerebellum-lab, args: [experiment=paper/radial, "paper.snapshots=[4,99]"], key: paper.snapshots}
- {id: paper_snapshots_scalar, prog: cerebellum-lab, args: [experiment=paper/radial, paper.snapshots=4], key: paper.snapshots}
- {id: paper_training_laps_text, prog: cerebellum-lab, args: [experiment=paper/contour, paper.training_laps=many], key: paper.training_laps}
- {id: paper_training_forever, prog: cerebellum-lab, args: [experiment=paper/random_reach, paper.training_iterations=100000000000], key: paper.training_iterations}
- {id: babbling_grade_after_the_end, prog: cerebellum-lab, args: [experiment=dm_babbling, "babbling_job.grade_at=[500,99999]"], key: babbling_job.grade_at.1}
- {id: dm_reference_speed_nan, prog: cerebellum-lab, args: [controller=dm, controller.coding.reference_speed=nan], key: controller.coding.reference_speed}
- {id: dm_coding_width_negative, prog: cerebellum-lab, args: [controller=dm, controller.coding.width=-1], key: controller.coding.width}
- {id: dm_cache_dir_is_a_file, prog: cerebellum-lab, make: {f: text_file}, args: [controller=dm, "controller.cache_dir={f}"], key: controller.cache_dir}
- {id: dm_cache_dir_unwritable, prog: cerebellum-lab, args: [controller=dm, controller.cache_dir=/sys/cerebellum_cache], key: controller.cache_dir}
- {id: dm_coverage_grid_zero, prog: cerebellum-lab, args: [controller=dm, controller.babbling.strategy=coverage, controller.babbling.grid=0], key: controller.babbling.grid}
- {id: dm_strategy_unknown, prog: cerebellum-lab, args: [controller=dm, controller.babbling.strategy=spiral], key: controller.babbling.strategy}
- {id: dm_checkpoint_every_negative, prog: cerebellum-lab, args: [controller=dm, controller.babbling.checkpoint_every=-5], key: controller.babbling.checkpoint_every}
- {id: dm_conjunctive_input_size_wrong, prog: cerebellum-lab, args: [controller=dm, controller.network.populations.input.assembly_size=20], key: controller.network.populations.input.assembly_size}
- {id: dm_conjunctive_normalise_unknown, prog: cerebellum-lab, args: [controller=dm, controller.coding.input_code.normalise=sum], key: controller.coding.input_code.normalise}
- {id: dm_conjunctive_grid_one, prog: cerebellum-lab, args: [controller=dm, "controller.coding.input_code.theta_grid=[1,6]"], key: controller.coding.input_code.theta_grid}
- {id: dm_conjunctive_reference_speed_zero, prog: cerebellum-lab, args: [controller=dm, controller.coding.reference_speed=0], key: controller.coding.reference_speed}
- {id: dm_even_drift_too_big, prog: cerebellum-lab, args: [controller=dm, controller.babbling.drift=2], key: controller.babbling.drift}
- {id: dm_even_without_drift, prog: cerebellum-lab, args: [controller=dm_paper, controller.babbling.strategy=even], key: controller.babbling.drift}
- {id: dm_novelty_cap_below_one, prog: cerebellum-lab, args: [controller=dm, controller.babbling.novelty_cap=0.5], key: controller.babbling.novelty_cap}
- {id: paper_dm_best_without_dm_cb, prog: cerebellum-lab, args: [paper_dm=best, controller=jacobian], key: paper_dm}
- {id: dm_revisit_unknown, prog: cerebellum-lab, args: [controller=dm, controller.babbling.revisit=worst], key: controller.babbling.revisit}
- {id: dm_revisit_error_with_random, prog: cerebellum-lab, args: [controller=dm_paper, controller.babbling.revisit=largest_error, controller.babbling.probe_every=2, controller.babbling.error_exponent=1, controller.babbling.error_smoothing=0.2], key: controller.babbling.revisit}
- {id: dm_probe_every_without_revisit, prog: cerebellum-lab, args: [controller=dm, controller.babbling.revisit=least_visited, controller.babbling.probe_every=2], key: controller.babbling.probe_every}
- {id: dm_revisit_error_probe_zero, prog: cerebellum-lab, args: [controller=dm, controller.babbling.revisit=largest_error, controller.babbling.probe_every=0, controller.babbling.error_exponent=1, controller.babbling.error_smoothing=0.2], key: controller.babbling.probe_every}
- {id: dm_revisit_error_exponent_negative, prog: cerebellum-lab, args: [controller=dm, controller.babbling.revisit=largest_error_per_visit, controller.babbling.probe_every=2, controller.babbling.error_exponent=-1, controller.babbling.error_smoothing=0.2], key: controller.babbling.error_exponent}
- {id: dm_revisit_error_smoothing_zero, prog: cerebellum-lab, args: [controller=dm, controller.babbling.revisit=largest_error, controller.babbling.probe_every=2, controller.babbling.error_exponent=1, controller.babbling.error_smoothing=0], key: controller.babbling.error_smoothing}
- {id: dm_cb_filter_negative, prog: cerebellum-lab, args: [controller=dm_cb, controller.smith.e_pred_filter_periods=-1], key: controller.smith.e_pred_filter_periods}
- {id: dm_cb_gain_zero, prog: cerebellum-lab, args: [controller=dm_cb, controller.smith.gain=0], key: controller.smith.gain}
- {id: dm_cb_settle_negative, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.coding.settle_steps=-1], key: controller.cb.coding.settle_steps}
- {id: dm_cb_teaching_unknown, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.coding.teaching=shout], key: controller.cb.coding.teaching}
- {id: dm_cb_dm_cache_is_a_file, prog: cerebellum-lab, make: {f: text_file}, args: [controller=dm_cb, "controller.dm.cache_dir={f}"], key: controller.dm.cache_dir}
- {id: controller_deleted, prog: cerebellum-lab, args: ["~controller"], key: controller}
- {id: region_radius_without_centre, prog: cerebellum-lab, args: [task=random, task.region.radius=0.1], key: task.region.center}
- {id: locked_posture_nan, prog: cerebellum-lab, args: [robot.locked_posture_deg.wrist_1_joint=nan], key: robot.locked_posture_deg.wrist_1_joint}
- {id: smith_delay_huge, prog: cerebellum-lab, args: [controller=smith, controller.delay=1000000000], key: controller.delay}
- {id: coarse_modes_huge, prog: cerebellum-lab, args: [controller=coarse, controller.n_modes=1000000000], key: controller.n_modes}
- {id: three_joints_with_the_dm, prog: cerebellum-lab, args: [robot=planar3, controller=dm, "task.center=[0.27,0.0]", task.radius=0.04], key: controller}
- {id: link_lengths_negative, prog: cerebellum-lab, args: [robot=planar3, "robot.link_lengths=[0.2,-0.1,0.1]", "task.center=[0.27,0.0]"], key: robot.link_lengths}
- {id: joint_ranges_too_few, prog: cerebellum-lab, args: [robot=planar3, "robot.joint_range_deg=[[10,80]]", "task.center=[0.27,0.0]"], key: robot.joint_range_deg}
- {id: run_dir_empty, prog: cerebellum-lab, args: ["hydra.run.dir="], key: hydra.run.dir}
- {id: config_dir_missing, prog: cerebellum-lab, args: ["--config-dir", "nowhere", task=radial], key: "--config-dir"}
- {id: config_dir_is_a_file, prog: cerebellum-lab, make: {f: text_file}, args: ["--config-dir", "{f}"], key: "--config-dir"}
- {id: network_null, prog: cerebellum-lab-network, args: [network=null], key: network}
- {id: network_yaml_not_utf8, prog: cerebellum-lab-network, make: {cfg: user_configs_binary}, args: ["--config-dir", "{cfg}", network=binary], key: binary}
- {id: override_syntax_error, prog: cerebellum-lab, args: ["task.center=[0.3,0.2"], key: "task.center"}
- {id: paper_checkpoint_not_npz, prog: cerebellum-lab-paper, make: {f: text_file}, args: ["controller.dm.checkpoint={f}"], key: "{f}"}
- {id: paper_seeds_too_many, prog: cerebellum-lab-paper, args: ["--seeds", "1000000"], key: "--seeds"}
- {id: grade_probes_too_many, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint}, args: ["{c}", "--grid", "3000", "--directions", "1"], key: "--grid"}
- {id: grade_short_weights_with_out, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_wrong_shape}, args: ["{c}", "--out", "grades"], key: weights}
- {id: grade_meta_nan, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_nan_meta}, args: ["{c}"], key: meta.robot.control_period}
- {id: report_out_nested_refused, prog: cerebellum-lab-report, make: {run: paper_run_garbage_mcap}, args: ["{run}", "--out", "a/b/report"], key: log.mcap}
- {id: replay_tiny_reward, prog: cerebellum-lab-replay, make: {c: nemo_case_tiny_reward}, args: ["{c}", "--out", "result.npz"], key: rounds to 0}
- {id: replay_npz_bomb, prog: cerebellum-lab-replay, make: {c: npz_bomb}, args: ["{c}", "--out", "result.npz"], key: istim}
- {id: replay_out_empty, prog: cerebellum-lab-replay, make: {c: nemo_case}, args: ["{c}", "--out", ""], key: "--out"}
- {id: replay_out_is_the_case, prog: cerebellum-lab-replay, make: {c: nemo_case}, args: ["{c}", "--out", "{c}"], key: "--out"}
- {id: grade_npz_bomb, prog: cerebellum-lab-grade-dm, make: {c: npz_bomb}, args: ["{c}"], key: "{c}"}

# --- cerebellum-lab-aggregate ----------------------------------------------------------------------
- {id: aggregate_not_a_folder, prog: cerebellum-lab-aggregate, args: [nowhere], key: nowhere}
- {id: aggregate_empty_folder, prog: cerebellum-lab-aggregate, make: {d: empty_folder}, args: ["{d}"], key: "{d}"}
- {id: aggregate_garbage_summary, prog: cerebellum-lab-aggregate, make: {d: sweep_garbage_summary}, args: ["{d}"], key: summary.json}
- {id: aggregate_no_arguments, prog: cerebellum-lab-aggregate, args: [], key: SWEEP_DIR}

# --- cerebellum-lab-export ------------------------------------------------------------------------
- {id: export_not_a_folder, prog: cerebellum-lab-export, args: [nowhere], key: RUN_DIR=nowhere}
- {id: export_run_dir_is_a_file, prog: cerebellum-lab-export, make: {f: text_file}, args: ["{f}"], key: RUN_DIR}
- {id: export_empty_folder, prog: cerebellum-lab-export, make: {d: empty_folder}, args: ["{d}"], key: "not a run folder"}
- {id: export_sweep_folder, prog: cerebellum-lab-export, make: {d: earlier_sweep}, args: ["{d}"], key: RUN_DIR}
- {id: export_paper_experiment_folder, prog: cerebellum-lab-export, make: {run: paper_run}, args: ["{run}"], key: without_cb}
- {id: export_no_log, prog: cerebellum-lab-export, make: {run: run_without_log}, args: ["{run}"], key: log.mcap}
- {id: export_garbage_log, prog: cerebellum-lab-export, make: {run: run_garbage_log}, args: ["{run}"], key: log.mcap}
- {id: export_empty_log, prog: cerebellum-lab-export, make: {run: run_empty_log}, args: ["{run}"], key: "holds no messages"}
- {id: export_not_a_run_config, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}"], key: config.yaml}
- {id: export_no_provenance, prog: cerebellum-lab-export, make: {run: run_without_provenance}, args: ["{run}"], key: provenance.started}
- {id: export_garbage_summary, prog: cerebellum-lab-export, make: {run: run_garbage_summary}, args: ["{run}"], key: summary.json}
- {id: export_nothing_to_export, prog: cerebellum-lab-export, make: {run: jacobian_run}, args: ["{run}"], key: jacobian}
- {id: export_unknown_format, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}", "--format", "neo"], key: "--format"}
- {id: export_format_without_value, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}", "--format"], key: "--format"}
- {id: export_out_not_nwb, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}", "--out", "out.txt"], key: "--out"}
- {id: export_out_is_the_log, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}", "--out", "{run}/log.mcap"], key: "--out"}
- {id: export_out_is_a_folder, prog: cerebellum-lab-export, make: {run: earlier_run, d: nwb_named_folder}, args: ["{run}", "--out", "{d}"], key: "--out"}
- {id: export_out_folder_missing, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}", "--out", "nowhere/x.nwb"], key: "--out"}
- {id: export_out_unwritable, prog: cerebellum-lab-export, make: {run: earlier_run}, args: ["{run}", "--out", "/sys/x.nwb"], key: "--out"}
- {id: export_no_arguments, prog: cerebellum-lab-export, args: [], key: RUN_DIR}

# --- found by a second independent review (202 cases, not kept here) -------------------------------
- {id: replay_out_device, prog: cerebellum-lab-replay, make: {c: nemo_case}, args: ["{c}", "--out", "/dev/full"], key: "--out"}
- {id: replay_bounds_inhibitory_positive, prog: cerebellum-lab-replay, make: {c: nemo_case_bad_bounds}, args: ["{c}", "--out", "r.npz"], key: stdp_bounds}
- {id: replay_unused_huge_array, prog: cerebellum-lab-replay, make: {c: nemo_case_with_bomb}, args: ["{c}", "--out", "r.npz"], key: "'a'"}
- {id: grade_nan_weights, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_nan_weights}, args: ["{c}"], key: weights}
- {id: grade_float16_weights, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_float16}, args: ["{c}"], key: weights}
- {id: grade_deep_meta, prog: cerebellum-lab-grade-dm, make: {c: dm_checkpoint_deep_meta}, args: ["{c}"], key: meta}
- {id: dm_checkpoint_nan_weights, prog: cerebellum-lab, make: {c: dm_checkpoint_nan_weights}, args: [controller=dm, "controller.checkpoint={c}"], key: weights}
- {id: resume_negative_iteration, prog: cerebellum-lab, make: {c: dm_checkpoint_negative_iteration}, args: [experiment=dm_babbling, "babbling_job.resume={c}"], key: iteration}
- {id: report_wrong_types, prog: cerebellum-lab-report, make: {run: paper_run_wrong_types}, args: ["{run}", "--out", "rep"], key: paper_run}
- {id: report_into_its_run, prog: cerebellum-lab-report, make: {run: paper_run}, args: ["{run}", "--out", "{run}"], key: "--out"}
- {id: report_deep_json, prog: cerebellum-lab-report, make: {run: paper_run_deep_json}, args: ["{run}", "--out", "rep"], key: summary.json}
- {id: cb_opposite_reward_tiny, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.coding.opposite_reward=-1e-9], key: controller.cb.coding.opposite_reward}
- {id: cb_dead_zone_negative, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.coding.io_dead_zone=-0.5], key: controller.cb.coding.io_dead_zone}
- {id: cb_dcn_noise_negative, prog: cerebellum-lab, args: [controller=dm_cb, controller.cb.coding.dcn_noise_std=-2], key: controller.cb.coding.dcn_noise_std}
- {id: dm_output_amplitude_huge, prog: cerebellum-lab, args: [controller=dm, controller.coding.output_amplitude=1e30], key: controller.coding.output_amplitude}
- {id: dm_coverage_grid_huge, prog: cerebellum-lab, args: [controller=dm, controller.babbling.strategy=coverage, controller.babbling.grid=100000], key: controller.babbling.grid}
- {id: babbling_job_grid_huge, prog: cerebellum-lab, args: [experiment=dm_babbling, babbling_job.grid=100000], key: babbling_job.grid}
- {id: babbling_job_directions_huge, prog: cerebellum-lab, args: [experiment=dm_babbling, babbling_job.directions=10000000], key: babbling_job.directions}
- {id: babbling_three_joints, prog: cerebellum-lab, args: [experiment=dm_babbling, robot=planar3], key: robot}
- {id: many_links_camera_check, prog: cerebellum-lab, args: [robot=planar3, "robot.link_lengths=[0.015,0.015,0.015,0.015,0.015,0.015,0.015,0.015,0.015,0.015,0.015,0.015]", "robot.joint_names=[a,b,c,d,e,f,g,h,i,j,k,l]", "robot.joint_range_deg=[[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0],[-20.0,20.0]]", "task.center=[5,5]"], key: task.center}
- {id: sweep_subdir_same, prog: cerebellum-lab, args: ["-m", "seed=0,1", hydra.sweep.subdir=same], key: hydra.sweep.subdir}
- {id: sweep_subdir_escape, prog: cerebellum-lab, args: ["-m", "seed=0,1", "hydra.sweep.subdir=../escaped_${hydra.job.num}"], key: hydra.sweep.subdir}
- {id: sweep_subdir_absolute, prog: cerebellum-lab, args: ["-m", "seed=0,1", hydra.sweep.subdir=/sys/cl_job], key: hydra.sweep.subdir}
- {id: sweeper_params_bad, prog: cerebellum-lab, args: ["-m", "+hydra.sweeper.params.seed='0,-3'"], key: seed}
- {id: paper_experiment_override, prog: cerebellum-lab-paper, args: [experiment=paper/contour], key: experiment}
- {id: paper_run_dir_override, prog: cerebellum-lab-paper, args: [hydra.run.dir=x], key: hydra.run.dir}
- {id: unknown_flag, prog: cerebellum-lab, args: ["--fast"], key: "--fast"}
- {id: cfg_bad_value, prog: cerebellum-lab, args: ["--cfg", "bogus"], key: "--cfg"}
- {id: network_unknown_flag, prog: cerebellum-lab-network, args: ["--jobs", "2"], key: "--jobs"}
- {id: run_dir_name_too_long, prog: cerebellum-lab, args: ["hydra.run.dir=runs/xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"], key: hydra.run.dir}
- {id: multirun_with_cfg, prog: cerebellum-lab, args: ["-m", "--cfg", "job"], key: "--multirun"}
- {id: job_name_with_slash, prog: cerebellum-lab, args: [hydra.job.name=a/b], key: hydra.job.name}

# --- the Optuna sweeper (hydra/sweeper=optuna): its settings, its search space and the jobs at the corners of a pairwise covering of its ranges
- {id: optuna_interval_reversed, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.02,0.005)"], key: task.speed}
- {id: optuna_interval_infinite, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,inf)"], key: task.speed}
- {id: optuna_log_interval_from_zero, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=tag(log,interval(0,0.02))"], key: task.speed}
- {id: optuna_unknown_tag, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=tag(sqrt,interval(0.005,0.02))"], key: task.speed}
- {id: optuna_interval_end_refused, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(-0.01,0.02)"], key: task.speed}
- {id: optuna_range_end_refused, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.n_targets=range(0,4)"], key: task.n_targets}
- {id: optuna_empty_range, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.n_targets=range(4,2)"], key: task.n_targets}
- {id: optuna_choice_refused, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.order=choice(by_target,sideways)"], key: task.order}
- {id: optuna_unknown_key, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.sped=interval(0.005,0.02)"], key: task.sped}
- {id: optuna_empty_space, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "seed=1"], key: hydra.sweeper.params}
- {id: optuna_hydra_key_in_space, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.job.name=a,b"], key: hydra.job.name}
- {id: optuna_without_multirun, prog: cerebellum-lab, args: ["hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)"], key: task.speed}
- {id: optuna_n_trials_zero, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.n_trials=0"], key: hydra.sweeper.n_trials}
- {id: optuna_n_jobs_text, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.n_jobs=many"], key: hydra.sweeper.n_jobs}
- {id: optuna_direction_unknown, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.direction=up"], key: hydra.sweeper.direction}
- {id: optuna_max_wall_negative, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.max_wall_s=-5"], key: hydra.sweeper.max_wall_s}
- {id: optuna_objective_not_a_key, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.objective='a b'"], key: hydra.sweeper.objective}
- {id: optuna_study_name_slash, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.study_name=a/b"], key: hydra.sweeper.study_name}
- {id: optuna_storage_unwritable, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.storage=sqlite:////sys/cl_study.db"], key: hydra.sweeper.storage}
- {id: optuna_storage_not_a_url, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.storage=study.db"], key: hydra.sweeper.storage}
- {id: optuna_storage_not_a_study, prog: cerebellum-lab, make: {f: text_file}, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.storage=sqlite:///{f}"], key: hydra.sweeper.storage}
- {id: optuna_sampler_not_optuna, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.sampler._target_=os.system"], key: hydra.sweeper.sampler}
- {id: optuna_sampler_option_the_sampler_lacks, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra/sweeper/sampler=random", "hydra.sweeper.sampler.n_startup_trials=5"], key: "hydra.sweeper.sampler.n_startup_trials=5: RandomSampler (hydra/sweeper/sampler=random) takes only seed"}
- {id: optuna_sampler_option_added, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra/sweeper/sampler=random", "+hydra.sweeper.sampler.n_startup_trials=5"], key: "hydra.sweeper.sampler.n_startup_trials=5: RandomSampler (hydra/sweeper/sampler=random) takes only seed"}
- {id: optuna_tune_cb_sampler_option_unknown, prog: cerebellum-lab, args: ["-m", "experiment=study/tune_cb", "hydra.sweeper.sampler.n_startup_trial=5"], key: "hydra.sweeper.sampler.n_startup_trial=5: TPESampler (hydra/sweeper/sampler=tpe) takes only"}
- {id: optuna_sampler_seed_null, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.sampler.seed=null"], key: hydra.sweeper.sampler.seed}
- {id: optuna_average_over_conflict, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "seed=3", "hydra.sweeper.average_over={seed:[1,2]}"], key: hydra.sweeper.average_over.seed}
- {id: optuna_average_over_bad_seed, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.average_over={seed:[1,-2]}"], key: seed}
- {id: optuna_preset_outside_package, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.preset.path=p.yaml", "hydra.sweeper.preset.package=controller.cb"], key: hydra.sweeper.preset.package}
- {id: optuna_preset_not_yaml, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.preset.path=p.txt"], key: hydra.sweeper.preset.path}
- {id: optuna_preset_user_path_escapes, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.preset.path=user://../tuned.yaml"], key: "hydra.sweeper.preset.path=user://../tuned.yaml"}
- {id: optuna_mixed_corner_refused, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task=random", "task.min_distance=interval(0.02,0.1)", "task.max_distance=interval(0.08,0.2)"], key: "task.min_distance=0.1: must be < task.max_distance (at the search space's corner task.min_distance=0.1, task.max_distance=0.08"}
- {id: optuna_preset_unwritable, prog: cerebellum-lab, args: ["-m", "hydra/sweeper=optuna", "task.speed=interval(0.005,0.02)", "hydra.sweeper.preset.path=/sys/cl/tuned.yaml"], key: hydra.sweeper.preset.path}
- {id: optuna_tune_cb_range_refused, prog: cerebellum-lab, args: ["-m", "experiment=study/tune_cb", "controller.cb.coding.io_rate_hz=interval(10,5000)"], key: controller.cb.coding.io_rate_hz}
- {id: optuna_tune_cb_mf_from_zero, prog: cerebellum-lab, args: ["-m", "experiment=study/tune_cb", "controller.cb.coding.mf_amplitude=interval(0,50)"], key: controller.cb.coding.mf_amplitude}
- {id: cb_preset_unknown, prog: cerebellum-lab, args: ["-m", "experiment=study/tuned_vs_hand", "controller/cb=hand,nowhere"], key: controller/cb}
