#include "common/config/trunk_options.h"

namespace camrl::config {

StatusOr<nn::TrunkOptions> TrunkOptionsFromConfig(const LearnerConfig& learner) {
  nn::TrunkOptions t;
  if (learner.activation() == "elu") {
    t.activation = nn::Activation::kElu;
  } else if (learner.activation() == "relu") {
    t.activation = nn::Activation::kRelu;
  } else {
    return InvalidArgumentError("learner.activation: unknown \"" + learner.activation() + "\" (elu | relu)");
  }
  const std::string& r = learner.regularisation();
  if (r == "batchnorm") {
    t.regularization = nn::Regularization::kBatchNorm;
  } else if (r == "none") {
    t.regularization = nn::Regularization::kNone;
  } else if (r == "dropout") {
    t.regularization = nn::Regularization::kDropout;
  } else if (r == "batchnorm+dropout") {
    t.regularization = nn::Regularization::kBatchNormDropout;
  } else {
    return InvalidArgumentError("learner.regularisation: unknown \"" + r +
                                "\" (batchnorm | none | dropout | batchnorm+dropout)");
  }
  t.dropout_rate = learner.dropout();
  return t;
}

}  // namespace camrl::config
