#include "dataset/dataset_builder.hpp"

#include "imupose/core/error.hpp"
#include "imupose/learn/detail/parallel_for.hpp"
#include "imupose/motion/kinematics.hpp"
#include "imupose/motion/motion_cleanup.hpp"
#include "io/body_model_yaml.hpp"
#include "io/csv_table.hpp"

#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <mutex>

namespace imupose::dataset {

std::uint64_t sequence_seed(std::uint64_t seed, const std::string& actor, const std::string& sequence) {
  std::uint64_t h = 0xCBF29CE484222325ULL;  // FNV-1a 64
  auto mix = [&h](const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 0x100000001B3ULL;
    }
    h ^= 0xFF;  // separator
    h *= 0x100000001B3ULL;
  };
  mix(actor);
  mix(sequence);
  std::uint64_t x = seed ^ h;
  return detail::splitmix64(x);
}

int TrainingSet::total_frames() const noexcept {
  int n = 0;
  for (const auto& s : sequences) n += s.frames();
  return n;
}

Eigen::MatrixXd TrainingSet::stacked_x() const {
  Eigen::MatrixXd out(total_frames(), static_cast<Eigen::Index>(feature_names.size()));
  Eigen::Index r = 0;
  for (const auto& s : sequences) {
    out.middleRows(r, s.x.rows()) = s.x;
    r += s.x.rows();
  }
  return out;
}

Eigen::MatrixXd TrainingSet::stacked_y() const {
  Eigen::MatrixXd out(total_frames(), static_cast<Eigen::Index>(target_names.size()));
  Eigen::Index r = 0;
  for (const auto& s : sequences) {
    out.middleRows(r, s.y.rows()) = s.y;
    r += s.y.rows();
  }
  return out;
}

std::vector<int> TrainingSet::row_sequence() const {
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(total_frames()));
  for (std::size_t i = 0; i < sequences.size(); ++i)
    out.insert(out.end(), static_cast<std::size_t>(sequences[i].frames()), static_cast<int>(i));
  return out;
}

namespace {

// Gravity components of the tracks of all sites, frames x 3*sites (continuous signals for alignment).
Eigen::MatrixXd gravity_signals(const std::vector<Eigen::MatrixX3d>& tracks) {
  const Eigen::Index n = tracks.empty() ? 0 : tracks.front().rows();
  Eigen::MatrixXd g(n, static_cast<Eigen::Index>(3 * tracks.size()));
  for (std::size_t s = 0; s < tracks.size(); ++s)
    for (Eigen::Index k = 0; k < n; ++k)
      g.block<1, 3>(k, static_cast<Eigen::Index>(3 * s)) =
          gravity_in_sensor(Eigen::Vector3d(tracks[s].row(k).transpose())).transpose();
  return g;
}

}  // namespace

SequenceData synthesize_sequence(const Motion& raw, const BodyModel& model, const SynthesisOptions& options,
                                 const std::string& actor, const std::string& activity,
                                 const std::string& sequence, int first_frame, int last_frame,
                                 const io::SensorLog* log) {
  if (options.layout.empty()) throw InvalidArgument(raw.source + ": no sensor sites selected");
  if (first_frame < 0 || first_frame >= raw.num_frames())
    throw InvalidArgument(raw.source + ": first_frame " + std::to_string(first_frame) + " outside 0.." +
                          std::to_string(raw.num_frames() - 1));
  const int last = last_frame < 0 ? raw.num_frames() - 1 : std::min(last_frame, raw.num_frames() - 1);
  if (last < first_frame) throw InvalidArgument(raw.source + ": empty frame range");
  Motion m = select_frames(raw, first_frame, last - first_frame + 1);
  if (options.drop_leading_frames) m = drop_leading_non_motion_frames(m);
  if (options.rate_hz > 0.0 && std::abs(options.rate_hz - m.frame_rate()) > 1e-9 * options.rate_hz)
    m = resample(m, options.rate_hz);
  if (m.num_frames() < 1) throw InvalidArgument(raw.source + ": no frames left after clean-up");

  const ForwardKinematics fk(m.skeleton, KinematicsOptions{model.up_axis});
  const std::vector<Pose> poses = fk.compute_all(m);
  // Mounting from the body model's standing reference pose (virtual_sensor.hpp: anatomical mounting),
  // so a site is strapped the same way on every skeleton.
  const Pose reference = reference_pose(m.skeleton, model.reference_pose, model.up_axis);
  const std::vector<VirtualSensor> sensors = make_virtual_sensors(
      m.skeleton, options.layout, options.placements, options.anatomical_mounting ? &reference : nullptr);

  SequenceData out;
  out.sequence = sequence;
  out.actor = actor;
  out.activity = activity;
  out.source = raw.source;
  out.frame_rate = m.frame_rate();
  out.truth = sensor_tracks(sensors, poses);
  Eigen::VectorXd time(m.num_frames());
  for (int k = 0; k < m.num_frames(); ++k) time(k) = k * m.frame_time;
  Eigen::MatrixXd y = JointAngleExtractor(model, m.skeleton).extract(m);
  out.body = make_body_skeleton(model, m.skeleton);

  std::vector<int> keep;  // frames kept (all, unless a log does not cover some)
  if (log == nullptr) {
    out.readings = out.truth;
    const std::uint64_t seq_seed = sequence_seed(options.seed, actor, sequence);
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      SensorNoise noise(options.noise, site_seed(seq_seed, static_cast<int>(sensors[s].site)));
      for (int k = 0; k < m.num_frames(); ++k)
        out.readings[s].row(k) = noise.apply(out.truth[s].row(k).transpose(), time(k)).transpose();
    }
    for (int k = 0; k < m.num_frames(); ++k) keep.push_back(k);
  } else {
    // Real readings: align the log's clock to the mocap by its gravity signals, then resample.
    std::vector<Eigen::VectorXd> log_t(sensors.size());
    std::vector<Eigen::MatrixX3d> log_ypr(sensors.size());
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      const int idx = log->site_index(site_name(sensors[s].site));
      if (idx < 0)
        throw InvalidArgument(raw.source + ": sensor log has no readings for site '" +
                              std::string(site_name(sensors[s].site)) + "'");
      log->site_track(idx, log_t[s], log_ypr[s]);
      if (log_t[s].size() < 2)
        throw InvalidArgument(raw.source + ": sensor log has fewer than 2 readings for site '" +
                              std::string(site_name(sensors[s].site)) + "'");
      // Duplicate timestamps (held samples) would make resampling ill-defined: keep the first.
      Eigen::Index w = 1;
      for (Eigen::Index i = 1; i < log_t[s].size(); ++i) {
        if (log_t[s](i) > log_t[s](w - 1)) {
          log_t[s](w) = log_t[s](i);
          log_ypr[s].row(w) = log_ypr[s].row(i);
          ++w;
        }
      }
      log_t[s].conservativeResize(w);
      log_ypr[s].conservativeResize(w, 3);
    }
    // Channels pooled over sites: resample every site's gravity on the first site's log clock.
    const Eigen::VectorXd& t0 = log_t.front();
    Eigen::MatrixXd log_signal(t0.size(), static_cast<Eigen::Index>(3 * sensors.size()));
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      const Eigen::MatrixX3d on_t0 = resample_ypr(log_t[s], log_ypr[s], t0);
      log_signal.middleCols(static_cast<Eigen::Index>(3 * s), 3) = gravity_signals({on_t0});
    }
    // Rows where a site is not covered are NaN: keep the rows where all are finite.
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < log_signal.rows(); ++i)
      if (log_signal.row(i).allFinite()) rows.push_back(i);
    Eigen::VectorXd tt(static_cast<Eigen::Index>(rows.size()));
    Eigen::MatrixXd vv(static_cast<Eigen::Index>(rows.size()), log_signal.cols());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      tt(static_cast<Eigen::Index>(i)) = t0(rows[i]);
      vv.row(static_cast<Eigen::Index>(i)) = log_signal.row(rows[i]);
    }
    const TimeOffsetEstimate est =
        estimate_time_offset(gravity_signals(out.truth), m.frame_rate(), 0.0, tt, vv, options.alignment);
    LogAlignment a;
    a.offset_s = est.offset_s;
    a.correlation = est.correlation;
    out.readings.resize(sensors.size());
    const Eigen::VectorXd query = time.array() - est.offset_s;  // log time of each mocap frame
    for (std::size_t s = 0; s < sensors.size(); ++s)
      out.readings[s] = resample_ypr(log_t[s], log_ypr[s], query);
    for (int k = 0; k < m.num_frames(); ++k) {
      bool ok = true;
      for (const auto& r : out.readings) ok = ok && r.row(k).allFinite();
      if (ok) keep.push_back(k);
    }
    a.frames_dropped = m.num_frames() - static_cast<int>(keep.size());
    out.alignment = a;
    if (keep.empty())
      throw InvalidArgument(raw.source +
                            ": the sensor log does not overlap the take after alignment (offset " +
                            std::to_string(est.offset_s) + " s)");
  }

  // Keep rows; features; targets.
  const auto n = static_cast<Eigen::Index>(keep.size());
  auto take_rows = [&](const auto& mat) {
    std::decay_t<decltype(mat)> r(n, mat.cols());
    for (Eigen::Index i = 0; i < n; ++i) r.row(i) = mat.row(keep[static_cast<std::size_t>(i)]);
    return r;
  };
  for (auto& r : out.readings) r = take_rows(r);
  for (auto& t : out.truth) t = take_rows(t);
  out.y = take_rows(y);
  out.time.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) out.time(i) = time(keep[static_cast<std::size_t>(i)]);

  SensorFeatures features(options.representation, static_cast<int>(sensors.size()));
  if (options.roll_centres.size() > 0) features.set_roll_centres(options.roll_centres);
  out.x = features.sequence(out.readings);
  return out;
}

SequenceData build_entry(const io::ManifestEntry& entry, const SynthesisOptions& options) {
  if (entry.body_model_path.empty())
    throw InvalidArgument("entries[" + std::to_string(entry.index) + "] (" + entry.file +
                          "): no body model resolved for skeleton '" + entry.skeleton + "'");
  const BodyModel model = io::load_body_model(entry.body_model_path);
  BvhOptions bvh;
  bvh.length_scale = model.length_scale;
  const Motion motion = load_bvh(entry.path, bvh);
  std::optional<io::SensorLog> log;
  if (!entry.sensor_log_path.empty()) log = io::read_sensor_log(entry.sensor_log_path);
  return synthesize_sequence(motion, model, options, entry.actor, entry.activity, entry.sequence,
                             entry.first_frame, entry.last_frame, log ? &*log : nullptr);
}

TrainingSet build_training_set(const std::vector<io::ManifestEntry>& entries, const SynthesisOptions& options,
                               const BuildProgress& progress, unsigned threads) {
  validate_layout(options.layout);  // before any file is read
  TrainingSet set;
  set.representation = options.representation;
  set.sites = site_names(options.layout);
  set.feature_names = feature_names(set.sites, options.representation);
  // Body models first, in manifest order and on this thread (few files, shared by many takes). An entry
  // whose model fails ends the list here; its error is thrown only after the entries before it were
  // built, so a take that fails earlier in the manifest is still the one reported, as when entries
  // were built one by one.
  std::map<std::string, BodyModel> models;  // nodes stay put: the pointers below remain valid
  std::vector<const BodyModel*> model_of;
  model_of.reserve(entries.size());
  std::exception_ptr model_failure;
  for (const io::ManifestEntry& e : entries) {
    try {
      if (e.body_model_path.empty())
        throw InvalidArgument("entries[" + std::to_string(e.index) + "] (" + e.file +
                              "): no body model resolved for skeleton '" + e.skeleton + "'");
      auto it = models.find(e.body_model_path);
      if (it == models.end())
        it = models.emplace(e.body_model_path, io::load_body_model(e.body_model_path)).first;
      const BodyModel& model = it->second;
      if (set.target_names.empty()) {
        set.target_names = model.dof_names();
      } else if (set.target_names != model.dof_names()) {
        throw InvalidArgument("entries[" + std::to_string(e.index) + "] (" + e.file + "): body model '" +
                              model.name + "' names its dofs differently from the set's first body model");
      }
      model_of.push_back(&model);
    } catch (...) {
      model_failure = std::current_exception();
      break;
    }
  }

  // The takes are independent (noise seeded per sequence, see the header): build them on the worker
  // threads into per-entry slots, so the set is the same for any thread count. parallel_for hands out
  // entries in increasing order, so once an entry failed, the later ones are skipped (every earlier
  // one has already started) and the failure of the first failing entry is rethrown.
  const std::size_t count = model_of.size();
  set.sequences.resize(count);
  std::atomic<std::size_t> first_failure{count};
  std::mutex progress_mutex;  // callbacks one at a time, `done` counted in completion order
  int done = 0;
  detail::parallel_for(count, threads, [&](std::size_t i) {
    if (i > first_failure.load()) return;
    try {
      const io::ManifestEntry& e = entries[i];
      BvhOptions bvh;
      bvh.length_scale = model_of[i]->length_scale;
      const Motion motion = load_bvh(e.path, bvh);
      std::optional<io::SensorLog> log;
      if (!e.sensor_log_path.empty()) log = io::read_sensor_log(e.sensor_log_path);
      set.sequences[i] = synthesize_sequence(motion, *model_of[i], options, e.actor, e.activity, e.sequence,
                                             e.first_frame, e.last_frame, log ? &*log : nullptr);
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, static_cast<int>(entries.size()), e);
      }
    } catch (...) {
      std::size_t f = first_failure.load();
      while (i < f && !first_failure.compare_exchange_weak(f, i)) {
      }
      throw;
    }
  });
  if (model_failure) std::rethrow_exception(model_failure);
  return set;
}

io::SensorLog sequence_sensor_log(const SequenceData& data, const std::vector<std::string>& sites,
                                  std::int64_t start_utime) {
  if (sites.size() != data.readings.size())
    throw InvalidArgument("sequence_sensor_log: " + std::to_string(sites.size()) + " site names for " +
                          std::to_string(data.readings.size()) + " sites");
  io::SensorLog log;
  log.comments.push_back("imupose sensor log: sequence " + data.sequence + ", activity " + data.activity +
                         ", from " + data.source);
  for (const auto& s : sites) log.add_site(s);
  log.samples.reserve(static_cast<std::size_t>(data.frames()) * sites.size());
  for (int k = 0; k < data.frames(); ++k) {
    const auto utime = start_utime + static_cast<std::int64_t>(std::llround(data.time(k) * 1e6));
    for (std::size_t s = 0; s < sites.size(); ++s) {
      SiteSample sample;
      sample.site = static_cast<int>(s);
      sample.utime = utime;
      sample.ypr = data.readings[s].row(k).transpose();
      log.samples.push_back(sample);
    }
  }
  return log;
}

void write_training_csv(const std::string& path, const TrainingSet& set) {
  std::vector<std::string> header{"sequence", "activity"};
  for (const auto& f : set.feature_names) header.push_back("x:" + f);
  for (const auto& t : set.target_names) header.push_back("y:" + t);
  std::vector<std::vector<std::string>> rows;
  rows.reserve(static_cast<std::size_t>(set.total_frames()));
  for (const auto& s : set.sequences) {
    const std::string seq = s.actor.empty() ? s.sequence : s.actor + "/" + s.sequence;
    for (int k = 0; k < s.frames(); ++k) {
      std::vector<std::string> row{seq, s.activity};
      row.reserve(header.size());
      for (Eigen::Index c = 0; c < s.x.cols(); ++c) row.push_back(io::format_double(s.x(k, c)));
      for (Eigen::Index c = 0; c < s.y.cols(); ++c) row.push_back(io::format_double(s.y(k, c)));
      rows.push_back(std::move(row));
    }
  }
  io::write_csv_atomic(path, header, rows);
}

}  // namespace imupose::dataset
