// main() of the test nodes that rostest starts next to the nodes under test.
#include <gtest/gtest.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "unik_test", ros::init_options::AnonymousName);
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
