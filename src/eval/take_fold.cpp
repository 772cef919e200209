#include "eval/take_fold.hpp"

#include "eval/method_fits.hpp"

namespace imupose::eval {

TakeFoldResult run_take_fold(const TakeFold& f, const StudyOptions& o, bool baselines) {
  const dataset::Dataset& d = *f.data;
  TakeFoldResult r{ErrorCell(d), {}};
  const auto ids = d.takes_of(f.actor, f.activity);
  std::vector<int> train;
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (static_cast<int>(i) != f.fold) train.push_back(ids[i]);
  const dataset::Take& test = d.takes[static_cast<std::size_t>(ids[static_cast<std::size_t>(f.fold)])];
  r.take = test.name;
  const MethodFits fits = fit_methods(f.activity, gather_frames(d, train, f.cols, f.cap),
                                      {dataset::select_columns(test.x, f.cols)}, o, baselines);
  for (int m = 0; m < kMethods; ++m)
    if (!fits.pred[m].empty()) r.cell.add_errors(static_cast<Method>(m), fits.pred[m][0], test.y, d);
  r.cell.add_fit(fits.gp_seconds, fits.train_frames);
  return r;
}

}  // namespace imupose::eval
