// The figure registry (figure.hpp).
#include <algorithm>

#include "heave/reproduce/figure.hpp"

#include "figs.hpp"

namespace heave::reproduce {

std::string_view verdict_name(Verdict v) {
  switch (v) {
    case Verdict::Reproduced:
      return "reproduced";
    case Verdict::Partly:
      return "partly";
    case Verdict::NotReproduced:
      return "not reproduced";
  }
  return "not reproduced";
}

const std::vector<FigureSpec>& figures() {
  static const std::vector<FigureSpec> all = {
      {"3-3", "Spin-down in air and water: fluid against bearing losses", detail::fig_3_3},
      {"4-1a", "SNR and cost reduction against the number of parameters N", detail::fig_4_1a},
      {"4-1b", "Variance split, SNR and the first update's improvement", detail::fig_4_1b},
      {"4-2", "Cart-pole swing-up: reshaped against symmetric Gaussian", detail::fig_4_2},
      {"4-3", "Shell SNR against sampling radius, with measurement noise", detail::fig_4_3},
      {"4-4", "Shell against Gaussian sampling on the plate", detail::fig_4_4},
      {"5-1", "Learning curves from sine and square starts (rigid wing)", detail::fig_5_1},
      {"5-2", "Waveforms during learning; the pitching wing's optimum", detail::fig_5_2},
      {"5-3", "The one-flap transient: two policies alternated", detail::fig_5_3},
      {"5-4", "Forward speed against flapping frequency", detail::fig_5_4},
  };
  return all;
}

const FigureSpec* find_figure(std::string_view id) {
  const auto& all = figures();
  const auto it = std::find_if(all.begin(), all.end(), [&](const FigureSpec& f) { return f.id == id; });
  return it == all.end() ? nullptr : &*it;
}

std::string figure_ids() {
  std::string s;
  for (const auto& f : figures()) s += (s.empty() ? "" : ", ") + f.id;
  return s;
}

}  // namespace heave::reproduce
