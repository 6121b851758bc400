pub mod elastic_joint_composite;
