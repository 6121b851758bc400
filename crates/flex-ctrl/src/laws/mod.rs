pub mod feliu_nested_loops;
