// Uses the installed headers and library: the response of a corner must be positive at the corner.
#include <cstdio>

#include <sightline/backend.hpp>
#include <sightline/harris.hpp>

int main() {
  cv::Mat img(32, 32, CV_8UC1, cv::Scalar(0));
  img(cv::Rect(16, 16, 16, 16)).setTo(255);
  const cv::Mat r = sightline::harris(img);
  const float corner = r.at<float>(16, 16), flat = r.at<float>(4, 4);
  std::printf("backends:");
  for (auto b : sightline::available_backends()) std::printf(" %s", sightline::backend_name(b).data());
  std::printf("\ncorner %g, flat %g\n", corner, flat);
  return corner > 0 && flat == 0 ? 0 : 1;
}
