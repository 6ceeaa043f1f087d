mission: x
	- [
%YAML 1.3
--- !<tag> &a *a
"\xff\u12