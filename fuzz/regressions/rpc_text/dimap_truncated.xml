<?xml version="1.0"?>
<Dimap_Document><Rational_Function_Model><Global_RFM><Direct_Model><SAMP_NUM_COEFF_1>0