# Txampl.
%“hyþÿ issue 3, ie: an .fzm