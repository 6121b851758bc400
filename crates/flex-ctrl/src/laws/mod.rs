pub mod output_regulation;
