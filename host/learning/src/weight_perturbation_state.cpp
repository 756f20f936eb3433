// WeightPerturbation::save / restore: a line-per-field text form, doubles as hex floats, so a
// restored learner continues bit-identically.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "heave/common/error.hpp"
#include "heave/learning/weight_perturbation.hpp"

namespace heave::learning {
namespace {

// Version 2 added relative_step, version 3 max_step (the step cap). Older texts are still read as
// the steps they took: version 1 absolute, versions 1 and 2 uncapped. An older binary refuses a
// newer text rather than run it another way.
constexpr const char* kMagic = "heave-weight-perturbation 3";
constexpr const char* kMagicV2 = "heave-weight-perturbation 2";
constexpr const char* kMagicV1 = "heave-weight-perturbation 1";

std::string vec(const Eigen::VectorXd& v) {
  std::string s = std::to_string(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) s += ' ' + hex_double(v[i]);
  return s;
}

Eigen::VectorXd parse_vec(const std::string& text, const std::string& what) {
  std::istringstream is(text);
  Eigen::Index n = -1;
  if (!(is >> n) || n < 0) throw std::invalid_argument("learner state: field '" + what + "' has no element count");
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string tok;
    if (!(is >> tok)) throw std::invalid_argument("learner state: field '" + what + "' is short of values");
    v[i] = parse_hex_double(tok, "learner state " + what);
  }
  return v;
}

const char* loss_name(RobustLoss l) {
  return l == RobustLoss::Huber ? "huber" : l == RobustLoss::Cauchy ? "cauchy" : "none";
}

RobustLoss parse_loss(const std::string& s) {
  if (s == "huber") return RobustLoss::Huber;
  if (s == "cauchy") return RobustLoss::Cauchy;
  if (s == "none") return RobustLoss::None;
  throw std::invalid_argument("learner state: regression_loss '" + s + "' (expected huber, cauchy or none)");
}

class Fields {
 public:
  explicit Fields(const std::string& text) {
    std::istringstream is(text);
    std::string line;
    if (!std::getline(is, line) || (line != kMagic && line != kMagicV2 && line != kMagicV1))
      throw std::invalid_argument(std::string("learner state: first line must be '") + kMagic + "' (or '" + kMagicV2 +
                                  "', '" + kMagicV1 + "')");
    version_ = line == kMagic ? 3 : line == kMagicV2 ? 2 : 1;
    while (std::getline(is, line)) {
      const auto sp = line.find(' ');
      map_[line.substr(0, sp)] = sp == std::string::npos ? "" : line.substr(sp + 1);
    }
  }
  const std::string& str(const std::string& key) const {
    const auto it = map_.find(key);
    if (it == map_.end()) throw std::invalid_argument("learner state: missing field '" + key + "'");
    return it->second;
  }
  int version() const { return version_; }
  bool has(const std::string& key) const { return map_.count(key) != 0; }
  double num(const std::string& key) const { return parse_hex_double(str(key), "learner state " + key); }
  std::uint64_t u64(const std::string& key) const {
    std::size_t pos = 0;
    const auto& s = str(key);
    const unsigned long long v = std::stoull(s, &pos);
    if (pos != s.size()) throw std::invalid_argument("learner state: field '" + key + "' is not an integer");
    return v;
  }

 private:
  std::map<std::string, std::string> map_;
  int version_ = 3;
};

}  // namespace

std::string WeightPerturbation::save() const {
  const auto& c = config_;
  std::ostringstream os;
  os << kMagic << '\n'
     << "initial " << vec(c.initial) << '\n'
     << "lower " << vec(c.lower) << '\n'
     << "upper " << vec(c.upper) << '\n'
     << "sigma " << hex_double(c.sigma) << '\n'
     << "learning_rate " << hex_double(c.learning_rate) << '\n'
     << "relative_step " << (c.relative_step ? 1 : 0) << '\n'
     << "max_step " << hex_double(c.max_step) << '\n'
     << "baseline_mode " << to_string(c.baseline) << '\n'
     << "baseline_decay " << hex_double(c.baseline_decay) << '\n'
     << "sampler " << to_string(c.sampler) << '\n'
     << "floor_fraction " << hex_double(c.floor_fraction) << '\n'
     << "max_reshape_dims " << c.max_reshape_dims << '\n'
     << "first_reshaped_trial " << c.first_reshaped_trial << '\n'
     << "estimate " << (c.estimate == EstimateKind::Momentum ? "momentum" : "regression") << '\n'
     << "momentum_decay " << hex_double(c.momentum_decay) << '\n'
     << "regression_window " << c.regression_window << '\n'
     << "regression_loss " << loss_name(c.regression_loss) << '\n'
     << "seed " << c.seed << '\n'
     << "w " << vec(w_) << '\n'
     << "baseline " << hex_double(baseline_) << '\n'
     << "has_baseline " << (has_baseline_ ? 1 : 0) << '\n'
     << "asks " << asks_ << '\n'
     << "tells " << tells_ << '\n'
     << "updates " << updates_ << '\n'
     << "rng " << rng_.save() << '\n'
     << "sampler_state " << sampler_->save_state() << '\n'
     << "estimate_state " << estimate_->save_state() << '\n';
  if (c.prior_gradient.size() != 0)  // only then, so texts without a prior read as they were
    os << "prior_gradient " << vec(c.prior_gradient) << '\n' << "prior_trials " << hex_double(c.prior_trials) << '\n';
  if (c.baseline == BaselineMode::Antithetic)  // only then, so older files still read as they were
    os << "mirror_due " << (mirror_due_ ? 1 : 0) << '\n'
       << "pair_trial " << pair_trial_ << '\n'
       << "pair_centre " << vec(pair_centre_) << '\n'
       << "pair_z " << vec(pair_z_) << '\n'
       << "partner_told " << (partner_told_ ? 1 : 0) << '\n'
       << "partner_trial " << partner_trial_ << '\n'
       << "partner_reward " << hex_double(partner_reward_) << '\n'
       << "partner_weight " << hex_double(partner_weight_) << '\n'
       << "partner_z " << vec(partner_z_) << '\n';
  return os.str();
}

WeightPerturbation WeightPerturbation::restore(const std::string& text) {
  const Fields f(text);
  WeightPerturbationConfig c;
  c.initial = parse_vec(f.str("initial"), "initial");
  c.lower = parse_vec(f.str("lower"), "lower");
  c.upper = parse_vec(f.str("upper"), "upper");
  c.sigma = f.num("sigma");
  c.learning_rate = f.num("learning_rate");
  // Version 1 checkpoints were written before the relative step existed: they ran eq. 4.1 as
  // written, and a restored learner must go on taking the steps it took.
  c.relative_step = f.version() >= 2 && f.u64("relative_step") != 0;
  c.max_step = f.version() >= 3 ? f.num("max_step") : 0.0;  // before version 3: uncapped
  try {
    c.baseline = parse_baseline_mode(f.str("baseline_mode"));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("learner state: ") + e.what());
  }
  c.baseline_decay = f.num("baseline_decay");
  c.sampler = parse_sampler_kind(f.str("sampler"));
  c.floor_fraction = f.num("floor_fraction");
  c.max_reshape_dims = f.u64("max_reshape_dims");
  c.first_reshaped_trial = f.u64("first_reshaped_trial");
  const auto& est = f.str("estimate");
  if (est != "momentum" && est != "regression")
    throw std::invalid_argument("learner state: estimate '" + est + "' (expected momentum or regression)");
  c.estimate = est == "momentum" ? EstimateKind::Momentum : EstimateKind::Regression;
  c.momentum_decay = f.num("momentum_decay");
  c.regression_window = f.u64("regression_window");
  c.regression_loss = parse_loss(f.str("regression_loss"));
  c.seed = f.u64("seed");
  if (f.has("prior_gradient")) {
    c.prior_gradient = parse_vec(f.str("prior_gradient"), "prior_gradient");
    c.prior_trials = f.num("prior_trials");
  }
  WeightPerturbation wp(c);
  wp.w_ = parse_vec(f.str("w"), "w");
  if (wp.w_.size() != c.initial.size()) throw std::invalid_argument("learner state: w and initial differ in size");
  wp.baseline_ = f.num("baseline");
  wp.has_baseline_ = f.u64("has_baseline") != 0;
  wp.asks_ = f.u64("asks");
  wp.tells_ = f.u64("tells");
  wp.updates_ = f.u64("updates");
  wp.rng_ = Rng::restore(f.str("rng"));
  wp.sampler_->restore_state(f.str("sampler_state"));
  wp.estimate_->restore_state(f.str("estimate_state"));
  if (c.baseline == BaselineMode::Antithetic) {
    wp.mirror_due_ = f.u64("mirror_due") != 0;
    wp.pair_trial_ = f.u64("pair_trial");
    wp.pair_centre_ = parse_vec(f.str("pair_centre"), "pair_centre");
    wp.pair_z_ = parse_vec(f.str("pair_z"), "pair_z");
    wp.partner_told_ = f.u64("partner_told") != 0;
    wp.partner_trial_ = f.u64("partner_trial");
    wp.partner_reward_ = f.num("partner_reward");
    wp.partner_weight_ = f.num("partner_weight");
    wp.partner_z_ = parse_vec(f.str("partner_z"), "partner_z");
    const auto n = c.initial.size();
    if ((wp.mirror_due_ && (wp.pair_centre_.size() != n || wp.pair_z_.size() != n)) ||
        (wp.partner_told_ && wp.partner_z_.size() != n))
      throw std::invalid_argument("learner state: an antithetic pair's vectors differ in size from initial");
  }
  return wp;
}

void WeightPerturbation::save_file(const std::filesystem::path& path) const {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << save();
    out.flush();
    if (!out) throw heave::Error("WeightPerturbation::save_file: cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);  // atomic on POSIX: readers see the old or the new file
}

WeightPerturbation WeightPerturbation::restore_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw heave::Error("WeightPerturbation::restore_file: cannot open " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return restore(ss.str());
}

}  // namespace heave::learning
