#include "blocks/aeroservo/channel_lti.h"

namespace aeroblocks::blocks {

ChannelLti tustin(const ChannelLti& continuous, double period) {
  const int n = continuous.order();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd p = (identity - continuous.a * (period / 2.0)).inverse();
  ChannelLti discrete;
  discrete.a = (identity + continuous.a * (period / 2.0)) * p;
  discrete.b = p * continuous.b * period;
  discrete.c = continuous.c * p;
  discrete.d = continuous.d + continuous.c * p * continuous.b * (period / 2.0);
  return discrete;
}

}  // namespace aeroblocks::blocks
