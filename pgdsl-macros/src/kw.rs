//! The DSL's keywords, declared once.

syn::custom_keyword!(system);
syn::custom_keyword!(params);
syn::custom_keyword!(z);
syn::custom_keyword!(chain);
syn::custom_keyword!(input);
syn::custom_keyword!(disturbance);
syn::custom_keyword!(interconnection);
syn::custom_keyword!(output);
syn::custom_keyword!(weighting);
syn::custom_keyword!(budget);
syn::custom_keyword!(linear);
syn::custom_keyword!(sin);
syn::custom_keyword!(d);
syn::custom_keyword!(dt);
syn::custom_keyword!(sum_j);
syn::custom_keyword!(j);
