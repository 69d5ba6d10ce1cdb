#include "common/config/trunk_options.h"

#include <gtest/gtest.h>

namespace camrl::config {
namespace {

TEST(TrunkOptionsFromConfig, ReadsActivationRegularisationAndDropout) {
  LearnerConfig l;
  l.set_activation("relu");
  l.set_regularisation("batchnorm+dropout");
  l.set_dropout(0.25f);
  auto t = TrunkOptionsFromConfig(l);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->activation, nn::Activation::kRelu);
  EXPECT_EQ(t->regularization, nn::Regularization::kBatchNormDropout);
  EXPECT_FLOAT_EQ(t->dropout_rate, 0.25f);
}

TEST(TrunkOptionsFromConfig, UnknownValuesNameTheFieldAndTheChoices) {
  LearnerConfig l;
  l.set_activation("tanh");
  auto t = TrunkOptionsFromConfig(l);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("learner.activation: unknown \"tanh\" (elu | relu)"), std::string::npos);
  l.set_activation("elu");
  l.set_regularisation("l2");
  t = TrunkOptionsFromConfig(l);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("learner.regularisation: unknown \"l2\""), std::string::npos);
}

}  // namespace
}  // namespace camrl::config
