#include "twin/db/schema.h"

namespace props::db {

const std::vector<std::string>& migrations() {
  static const std::vector<std::string> m = {
      // Version 1.
      R"sql(
-- Dies.
CREATE TABLE die (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  cad_file TEXT NOT NULL,
  unit TEXT NOT NULL CHECK (unit IN ('m', 'mm', 'in'))
);
CREATE TABLE die_face (
  id INTEGER PRIMARY KEY,
  die_id INTEGER NOT NULL REFERENCES die(id) ON DELETE CASCADE,
  face_index INTEGER NOT NULL CHECK (face_index >= 0),
  surface_type TEXT NOT NULL,
  u_degree INTEGER CHECK (u_degree >= 0),
  v_degree INTEGER CHECK (v_degree >= 0),
  trimmed INTEGER NOT NULL CHECK (trimmed IN (0, 1)),
  area_m2 REAL CHECK (area_m2 >= 0),
  UNIQUE (die_id, face_index)
);
CREATE TABLE die_mesh (
  id INTEGER PRIMARY KEY,
  die_id INTEGER NOT NULL REFERENCES die(id) ON DELETE CASCADE,
  face_index INTEGER NOT NULL CHECK (face_index >= 0),
  chordal_tolerance_m REAL NOT NULL CHECK (chordal_tolerance_m > 0),
  max_deviation_m REAL CHECK (max_deviation_m >= 0),
  vertices_m BLOB NOT NULL,
  triangles BLOB NOT NULL
);

-- Devices and parts of the cell.
CREATE TABLE robot (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  urdf_file TEXT NOT NULL,
  base_link TEXT NOT NULL,
  tip_link TEXT NOT NULL,
  dof INTEGER NOT NULL CHECK (dof >= 0),
  tip_x_m REAL NOT NULL, tip_y_m REAL NOT NULL, tip_z_m REAL NOT NULL,
  tip_qw REAL NOT NULL, tip_qx REAL NOT NULL, tip_qy REAL NOT NULL, tip_qz REAL NOT NULL
);
CREATE TABLE robot_joint (
  robot_id INTEGER NOT NULL REFERENCES robot(id) ON DELETE CASCADE,
  k INTEGER NOT NULL CHECK (k >= 1),
  name TEXT NOT NULL,
  type TEXT NOT NULL CHECK (type IN ('revolute', 'prismatic')),
  ux REAL NOT NULL, uy REAL NOT NULL, uz REAL NOT NULL,
  bx_m REAL NOT NULL, by_m REAL NOT NULL, bz_m REAL NOT NULL,
  bounded INTEGER NOT NULL CHECK (bounded IN (0, 1)),
  lower_limit REAL, upper_limit REAL,
  velocity_limit REAL NOT NULL CHECK (velocity_limit >= 0),
  effort_limit REAL NOT NULL CHECK (effort_limit >= 0),
  CHECK (bounded = 0 OR lower_limit <= upper_limit),
  PRIMARY KEY (robot_id, k)
) WITHOUT ROWID;
CREATE TABLE tool (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  mount_x_m REAL NOT NULL, mount_y_m REAL NOT NULL, mount_z_m REAL NOT NULL,
  mount_qw REAL NOT NULL, mount_qx REAL NOT NULL, mount_qy REAL NOT NULL, mount_qz REAL NOT NULL,
  tcp_x_m REAL NOT NULL, tcp_y_m REAL NOT NULL, tcp_z_m REAL NOT NULL,
  tcp_qw REAL NOT NULL, tcp_qx REAL NOT NULL, tcp_qy REAL NOT NULL, tcp_qz REAL NOT NULL,
  axis_x REAL NOT NULL, axis_y REAL NOT NULL, axis_z REAL NOT NULL,
  stroke_m REAL NOT NULL CHECK (stroke_m > 0),
  stiffness_n_per_m REAL NOT NULL CHECK (stiffness_n_per_m > 0),
  preload_n REAL NOT NULL CHECK (preload_n >= 0),
  damping_n_s_per_m REAL NOT NULL CHECK (damping_n_s_per_m >= 0)
);
CREATE TABLE tool_tip (
  id INTEGER PRIMARY KEY,
  tool_id INTEGER NOT NULL REFERENCES tool(id) ON DELETE CASCADE,
  shape TEXT NOT NULL CHECK (shape IN ('sphere', 'disc')),
  radius_m REAL NOT NULL CHECK (radius_m > 0)
);

-- Simulation data, tied together by a task.
CREATE TABLE task (
  id INTEGER PRIMARY KEY,
  scenario_name TEXT NOT NULL,
  scenario_file TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('running', 'complete', 'failed')),
  started_utc TEXT NOT NULL,
  finished_utc TEXT,
  run_dir TEXT,
  robot_id INTEGER REFERENCES robot(id) ON DELETE RESTRICT,
  die_id INTEGER REFERENCES die(id) ON DELETE RESTRICT,
  tool_id INTEGER REFERENCES tool(id) ON DELETE RESTRICT
);
CREATE TABLE cell_part (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('table', 'tool_stand', 'fixture')),
  UNIQUE (task_id, name)
);
CREATE TABLE part_polyhedron (
  id INTEGER PRIMARY KEY,
  part_id INTEGER NOT NULL REFERENCES cell_part(id) ON DELETE CASCADE,
  piece INTEGER NOT NULL CHECK (piece >= 0),
  plane_count INTEGER NOT NULL CHECK (plane_count >= 4),
  planes BLOB NOT NULL,     -- plane_count x (nx, ny, nz, d_m), float64, part frame
  vertices_m BLOB NOT NULL  -- (x, y, z) float64, part frame
);
CREATE TABLE layout (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  object TEXT NOT NULL CHECK (object IN ('robot', 'die', 'table', 'tool_stand', 'fixture')),
  name TEXT NOT NULL,
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL
);
CREATE TABLE tool_path (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  face_index INTEGER,
  pattern TEXT NOT NULL,
  UNIQUE (task_id, seq)
);
CREATE TABLE tool_path_point (
  tool_path_id INTEGER NOT NULL REFERENCES tool_path(id) ON DELETE CASCADE,
  i INTEGER NOT NULL CHECK (i >= 0),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  axis_x REAL NOT NULL, axis_y REAL NOT NULL, axis_z REAL NOT NULL,
  feed_m_per_s REAL NOT NULL CHECK (feed_m_per_s >= 0),
  kind INTEGER NOT NULL CHECK (kind BETWEEN 0 AND 3),  -- approach, polish, link, retract
  pass INTEGER NOT NULL,
  PRIMARY KEY (tool_path_id, i)
) WITHOUT ROWID;
CREATE TABLE tooling_sequence (
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  position INTEGER NOT NULL CHECK (position >= 0),
  tool_path_id INTEGER NOT NULL REFERENCES tool_path(id) ON DELETE CASCADE,
  PRIMARY KEY (task_id, position)
) WITHOUT ROWID;
CREATE TABLE good_path (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  tool_path_id INTEGER REFERENCES tool_path(id) ON DELETE CASCADE,
  exportable INTEGER NOT NULL DEFAULT 0 CHECK (exportable IN (0, 1))
);
CREATE TABLE good_path_point (
  good_path_id INTEGER NOT NULL REFERENCES good_path(id) ON DELETE CASCADE,
  i INTEGER NOT NULL CHECK (i >= 0),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  axis_x REAL NOT NULL, axis_y REAL NOT NULL, axis_z REAL NOT NULL,
  feed_m_per_s REAL NOT NULL CHECK (feed_m_per_s >= 0),
  kind INTEGER NOT NULL CHECK (kind BETWEEN 0 AND 3),
  joints_rad BLOB,
  PRIMARY KEY (good_path_id, i)
) WITHOUT ROWID;
CREATE TABLE collision_mark (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  face_index INTEGER NOT NULL CHECK (face_index >= 0),
  u REAL NOT NULL, v REAL NOT NULL,
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  collides INTEGER NOT NULL CHECK (collides IN (0, 1))
);
CREATE TABLE run (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  substep_s REAL NOT NULL CHECK (substep_s > 0),
  force_target_n REAL NOT NULL CHECK (force_target_n > 0),
  force_tolerance_n REAL NOT NULL CHECK (force_tolerance_n > 0),
  passed INTEGER CHECK (passed IN (0, 1)),
  metrics_json TEXT
);
CREATE TABLE run_sample (
  run_id INTEGER NOT NULL REFERENCES run(id) ON DELETE CASCADE,
  i INTEGER NOT NULL CHECK (i >= 0),
  t_s REAL NOT NULL CHECK (t_s >= 0),
  path_index INTEGER,
  force_n REAL, lateral_force_n REAL, compression_m REAL,
  contacts INTEGER CHECK (contacts >= 0),
  PRIMARY KEY (run_id, i)
) WITHOUT ROWID;
CREATE TABLE export (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  language TEXT NOT NULL,
  file TEXT NOT NULL,
  created_utc TEXT NOT NULL
);

CREATE INDEX task_status ON task(status);
CREATE INDEX die_face_die ON die_face(die_id);
CREATE INDEX die_mesh_die ON die_mesh(die_id);
CREATE INDEX tool_tip_tool ON tool_tip(tool_id);
CREATE INDEX cell_part_task ON cell_part(task_id);
CREATE INDEX part_polyhedron_part ON part_polyhedron(part_id);
CREATE INDEX layout_task ON layout(task_id);
CREATE INDEX tool_path_task ON tool_path(task_id);
CREATE INDEX tooling_sequence_path ON tooling_sequence(tool_path_id);
CREATE INDEX good_path_task ON good_path(task_id);
CREATE INDEX collision_mark_task ON collision_mark(task_id);
CREATE INDEX run_task ON run(task_id);
CREATE INDEX export_task ON export(task_id);
)sql",
      // Version 2: what a physics run records per substep, and where its force left the band.
      R"sql(
ALTER TABLE run ADD COLUMN sim_time_s REAL;
ALTER TABLE run ADD COLUMN wall_time_s REAL;
ALTER TABLE run_sample ADD COLUMN pass INTEGER;
ALTER TABLE run_sample ADD COLUMN kind INTEGER CHECK (kind BETWEEN 0 AND 3);
ALTER TABLE run_sample ADD COLUMN cmd_x_m REAL;
ALTER TABLE run_sample ADD COLUMN cmd_y_m REAL;
ALTER TABLE run_sample ADD COLUMN cmd_z_m REAL;
ALTER TABLE run_sample ADD COLUMN tcp_x_m REAL;
ALTER TABLE run_sample ADD COLUMN tcp_y_m REAL;
ALTER TABLE run_sample ADD COLUMN tcp_z_m REAL;
ALTER TABLE run_sample ADD COLUMN spring_force_n REAL;
ALTER TABLE run_sample ADD COLUMN contact_x_m REAL;
ALTER TABLE run_sample ADD COLUMN contact_y_m REAL;
ALTER TABLE run_sample ADD COLUMN contact_z_m REAL;
ALTER TABLE run_sample ADD COLUMN joint_error_rad REAL;
CREATE TABLE run_failed_segment (
  run_id INTEGER NOT NULL REFERENCES run(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  path INTEGER NOT NULL,
  pass INTEGER NOT NULL,
  first_point INTEGER NOT NULL,
  last_point INTEGER NOT NULL,
  t_begin_s REAL NOT NULL,
  t_end_s REAL NOT NULL,
  samples INTEGER NOT NULL CHECK (samples >= 0),
  reason TEXT NOT NULL,
  worst_force_n REAL NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
)sql",
      // Version 3: the frame of each tool path's points (the runs stored them in the world
      // frame); the process that runs a task (a task `running` whose process is gone is shown
      // `interrupted`); run samples stored compactly, one block a pass (twin/db/sample_codec.h
      // has the blob's layout). run_sample keeps the rows of runs stored before; `export-csv
      // run_sample` gives both in its columns.
      R"sql(
ALTER TABLE tool_path ADD COLUMN frame TEXT NOT NULL DEFAULT 'world'
  CHECK (frame IN ('die', 'world'));
ALTER TABLE task ADD COLUMN pid INTEGER;
CREATE TABLE run_sample_block (
  run_id INTEGER NOT NULL REFERENCES run(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  first_i INTEGER NOT NULL CHECK (first_i >= 0),
  samples INTEGER NOT NULL CHECK (samples > 0),
  path INTEGER NOT NULL,
  pass INTEGER NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
)sql",
      // Version 4: the good path (planners/good_path.h). A good path is one run of free polish
      // points (seq: its place in the trajectory; tool_path_id: the planned path it was cut
      // from); its points are the trajectory's knots, the moves to it included, with their time.
      // collision_mark, never written before, is made again with the mark (0 free, 1 colliding
      // at every orientation tried, 2 unreachable), the reason and the point's place.
      R"sql(
ALTER TABLE good_path ADD COLUMN seq INTEGER CHECK (seq >= 0);
ALTER TABLE good_path ADD COLUMN face_index INTEGER;
ALTER TABLE good_path_point ADD COLUMN t_s REAL;
DROP TABLE collision_mark;
CREATE TABLE collision_mark (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  face_index INTEGER CHECK (face_index >= 0),  -- NULL: a path on no face of the die
  pass INTEGER NOT NULL,
  idx INTEGER NOT NULL CHECK (idx >= 0),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  mark INTEGER NOT NULL CHECK (mark IN (0, 1, 2)),
  reason TEXT NOT NULL DEFAULT '',
  tilt_rad REAL,
  UNIQUE (task_id, idx)
);
CREATE INDEX collision_mark_task ON collision_mark(task_id);
)sql",
      // Version 5: what a run can be replayed and checked from (props replay, props check): the
      // program's version, the scenario file as it was, every input file's sha256, and the
      // run's metrics (twin/pipeline/metrics.h; value as JSON text).
      R"sql(
ALTER TABLE task ADD COLUMN props_version TEXT;
ALTER TABLE task ADD COLUMN scenario_text TEXT;
CREATE TABLE task_input (
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  role TEXT NOT NULL CHECK (role IN ('scenario', 'urdf', 'mesh', 'die')),
  file TEXT NOT NULL,
  sha256 TEXT NOT NULL CHECK (length(sha256) = 64),
  PRIMARY KEY (task_id, file)
) WITHOUT ROWID;
CREATE TABLE task_metric (
  task_id INTEGER NOT NULL REFERENCES task(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY (task_id, name)
) WITHOUT ROWID;
)sql",
      // Version 6: die.scale, the factor the part was made larger by (die.unit, the unit its
      // coordinates were read in, is the column it always was).
      R"sql(
ALTER TABLE die ADD COLUMN scale REAL NOT NULL DEFAULT 1 CHECK (scale > 0);
)sql",
      // Version 7: each export of the program (props export, outputs.export): its folder, its
      // files (JSON [{"name", "sha256"}]), the SHA-256 of that list, whether the run was
      // validated or the export forced, the calibration used ('none' until there is one), and
      // what reading it back measured. `file` is the main program's path.
      R"sql(
ALTER TABLE export ADD COLUMN out_dir TEXT;
ALTER TABLE export ADD COLUMN files TEXT;
ALTER TABLE export ADD COLUMN sha256 TEXT CHECK (sha256 IS NULL OR length(sha256) = 64);
ALTER TABLE export ADD COLUMN validated INTEGER CHECK (validated IN (0, 1));
ALTER TABLE export ADD COLUMN forced INTEGER CHECK (forced IN (0, 1));
ALTER TABLE export ADD COLUMN calibration TEXT;
ALTER TABLE export ADD COLUMN points INTEGER CHECK (points >= 0);
ALTER TABLE export ADD COLUMN parts INTEGER CHECK (parts >= 0);
ALTER TABLE export ADD COLUMN max_pos_err_m REAL;
ALTER TABLE export ADD COLUMN max_rot_err_rad REAL;
ALTER TABLE export ADD COLUMN max_joint_err_rad REAL;
ALTER TABLE export ADD COLUMN config_mismatches INTEGER;
ALTER TABLE export ADD COLUMN trajectory_sha256 TEXT;
)sql",
      // Version 8: the calibration a task was planned with (scenario key calibration): the
      // robot's (props calibrate robot's report, the calibrated URDF and its SHA-256, its rms
      // after and parameters identified) and the die's registration (its report, the pose in
      // the robot's base frame as JSON {"xyz_m", "rpy_deg"}, the rms, the points), and `label`,
      // what the task's export rows name as their calibration.
      R"sql(
CREATE TABLE calibration (
  task_id INTEGER PRIMARY KEY REFERENCES task(id) ON DELETE CASCADE,
  robot_report TEXT,
  robot_urdf TEXT,
  robot_urdf_sha256 TEXT CHECK (robot_urdf_sha256 IS NULL OR length(robot_urdf_sha256) = 64),
  robot_rms_after_mm REAL CHECK (robot_rms_after_mm IS NULL OR robot_rms_after_mm >= 0),
  robot_identified INTEGER CHECK (robot_identified IS NULL OR robot_identified >= 0),
  die_report TEXT,
  die_pose TEXT,
  die_rms_mm REAL CHECK (die_rms_mm IS NULL OR die_rms_mm >= 0),
  die_points INTEGER CHECK (die_points IS NULL OR die_points >= 0),
  label TEXT NOT NULL
);
)sql",
      // Version 9: why a failed task failed (the error as printed, its stage named).
      R"sql(
ALTER TABLE task ADD COLUMN error TEXT;
)sql",
      // Version 10: the robot's export settings as the task was planned with them (scenario key
      // robot.export): INFORM's pulses per degree of each axis, numbers separated by commas
      // ('' none given: 1000 each). NULL: a task stored before version 10.
      R"sql(
ALTER TABLE task ADD COLUMN inform_pulses_per_deg TEXT;
)sql",
  };
  return m;
}

const std::vector<ExportableTable>& exportableTables() {
  static const std::vector<ExportableTable> t = {
      {"task", "id = ?1"},
      {"robot", "id = (SELECT robot_id FROM task WHERE id = ?1)"},
      {"robot_joint", "robot_id = (SELECT robot_id FROM task WHERE id = ?1)"},
      {"tool", "id = (SELECT tool_id FROM task WHERE id = ?1)"},
      {"tool_tip", "tool_id = (SELECT tool_id FROM task WHERE id = ?1)"},
      {"die", "id = (SELECT die_id FROM task WHERE id = ?1)"},
      {"die_face", "die_id = (SELECT die_id FROM task WHERE id = ?1)"},
      {"cell_part", "task_id = ?1"},
      {"calibration", "task_id = ?1"},
      {"layout", "task_id = ?1"},
      {"tool_path", "task_id = ?1"},
      {"tool_path_point", "tool_path_id IN (SELECT id FROM tool_path WHERE task_id = ?1)"},
      {"tooling_sequence", "task_id = ?1"},
      {"good_path", "task_id = ?1"},
      {"good_path_point", "good_path_id IN (SELECT id FROM good_path WHERE task_id = ?1)"},
      {"collision_mark", "task_id = ?1"},
      {"run", "task_id = ?1"},
      {"run_sample", "run_id IN (SELECT id FROM run WHERE task_id = ?1)"},
      {"run_failed_segment", "run_id IN (SELECT id FROM run WHERE task_id = ?1)"},
      {"export", "task_id = ?1"},
      {"task_input", "task_id = ?1"},
      {"task_metric", "task_id = ?1"},
  };
  return t;
}

}  // namespace props::db
