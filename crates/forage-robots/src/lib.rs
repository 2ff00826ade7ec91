//! forage on real robots: the mission's controllers, allocation, pucks and
//! homes run in forage while each robot's body is outside, a ROS 2 robot
//! reached through rmw_zenoh (ROS 2's Zenoh middleware). See
//! docs/robots.md.
//!
//! | module | job |
//! |---|---|
//! | [`cdr`] | plain CDR, the ROS 2 wire encoding |
//! | [`msg`] | `geometry_msgs/Twist` and `nav_msgs/Odometry` |
//! | [`names`] | rmw_zenoh's key expressions, liveliness tokens, attachment, GIDs |
//! | [`bus`] | the Zenoh session (the only module that touches Zenoh) |
//! | [`link`] | which odometry to believe, when a robot is lost and back, what was observed |
//! | [`drive_math`] | poses and frames, the differential-drive command, the unicycle |
//! | [`fleet`] | the fleet double: simulated bodies behind a worsened network |
//! | [`throttle`] | rate-limited warnings |

pub mod bus;
pub mod cdr;
pub mod drive_math;
pub mod fleet;
pub mod link;
pub mod msg;
pub mod names;
pub mod throttle;
