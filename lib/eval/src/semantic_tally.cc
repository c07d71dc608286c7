#include "semantic_tally.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace satstereo::internal {

std::map<std::uint8_t, double> IouByClass(const std::map<std::uint8_t, ClassScore>& scores) {
  std::map<std::uint8_t, double> iou;
  for (const auto& [code, score] : scores) iou[code] = score.iou;
  return iou;
}

namespace {

double Iou(const ClassScore& s) {
  const std::int64_t denominator = s.true_positives + s.false_positives + s.false_negatives;
  return denominator == 0 ? std::numeric_limits<double>::quiet_NaN()
                          : static_cast<double>(s.true_positives) / static_cast<double>(denominator);
}

double MeanOfPresent(const std::map<std::uint8_t, ClassScore>& scores) {
  double sum = 0;
  int count = 0;
  for (const auto& [label, s] : scores) {
    if (std::isnan(s.iou)) continue;
    sum += s.iou;
    ++count;
  }
  return count == 0 ? std::numeric_limits<double>::quiet_NaN() : sum / count;
}

}  // namespace

SemanticTally::SemanticTally(const std::vector<std::uint8_t>& classes, bool strict)
    : classes_(classes),
      strict_(strict),
      plain_(classes.size()),
      combined_(classes.size()),
      confusion_(classes.size(), std::vector<std::int64_t>(classes.size() + 1, 0)) {}

std::size_t SemanticTally::IndexOf(std::uint8_t label) const {
  return static_cast<std::size_t>(std::find(classes_.begin(), classes_.end(), label) - classes_.begin());
}

bool SemanticTally::Scored(std::uint8_t label) const { return IndexOf(label) < classes_.size(); }

void SemanticTally::Add(std::uint8_t truth, std::uint8_t predicted, bool measured, bool within) {
  const std::size_t r = IndexOf(truth), p = IndexOf(predicted);
  ++confusion_[r][std::min(p, classes_.size())];
  const bool water = truth == 9;
  const bool measurement_ok = !measured || (water && !strict_) || within;
  if (p == r) {
    ++plain_[r].true_positives;
    if (measurement_ok) {
      ++combined_[r].true_positives;
    } else if (strict_) {
      ++combined_[r].false_negatives;
    }
    return;
  }
  ++plain_[r].false_negatives;
  ++combined_[r].false_negatives;
  if (p < classes_.size()) {
    ++plain_[p].false_positives;
    ++combined_[p].false_positives;
  }
}

void SemanticTally::Finish(std::map<std::uint8_t, ClassScore>* plain, std::map<std::uint8_t, ClassScore>* combined,
                           double* miou, double* combined_miou) const {
  for (std::size_t k = 0; k < classes_.size(); ++k) {
    ClassScore a = plain_[k], b = combined_[k];
    a.iou = Iou(a);
    b.iou = Iou(b);
    (*plain)[classes_[k]] = a;
    (*combined)[classes_[k]] = b;
  }
  *miou = MeanOfPresent(*plain);
  *combined_miou = MeanOfPresent(*combined);
}

}  // namespace satstereo::internal
