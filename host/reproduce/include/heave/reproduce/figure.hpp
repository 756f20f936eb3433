// `heave reproduce` (docs/reproduce.md): the thesis' figures regenerated, one function per figure.
// Each runs its experiment at a size (Quick for CI, Full for the thesis' own counts), writes
// <id>.csv and <id>.png (gnuplot) into the output directory and returns its numbers with a verdict
// from a criterion fixed in its source file before any run (a named constant per figure).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "heave/common/error.hpp"

namespace heave::reproduce {

class ReproduceError : public heave::Error {
 public:
  using heave::Error::Error;
};

enum class Size { Quick, Full };
enum class Verdict { Reproduced, Partly, NotReproduced };
std::string_view verdict_name(Verdict v);  // "reproduced", "partly", "not reproduced"

struct FigureContext {
  Size size = Size::Quick;
  std::filesystem::path out_dir;
  int jobs = 1;  // threads a figure may use for its independent runs
};

struct FigureResult {
  std::string id, title;
  std::string thesis;     // the thesis' statement
  std::string criterion;  // what decides the verdict (written before the run)
  std::string ours;       // our numbers, markdown
  std::string key_ours, key_thesis;
  std::string size_note;  // how large this run was
  Verdict verdict = Verdict::NotReproduced;
  std::map<std::string, double> numbers;  // named results, for the tests and the CSV readers
  double seconds = 0.0;
  std::vector<std::filesystem::path> files;
};

using FigureFn = std::function<FigureResult(const FigureContext&)>;

struct FigureSpec {
  std::string id;
  std::string title;
  FigureFn run;
};

// Every figure, in the order the report lists them.
const std::vector<FigureSpec>& figures();
// nullptr when `id` is none of figures()' ids.
const FigureSpec* find_figure(std::string_view id);
// "4-1a, 4-1b, ..." for error messages.
std::string figure_ids();

}  // namespace heave::reproduce
