% Consumer of `symdock export --format hdf5`: GNU Octave loads the file (load, HDF5 reader) and
% prints the sizes and a few values at full precision for the test to compare with the csv export.
% Usage: octave-cli --no-gui --quiet load_hdf5.m FILE
args = argv();
s = load("-hdf5", args{1});
names = fieldnames(s);
printf("variables %s\n", strjoin(sort(names'), ","));
% HDF5 datasets are row-major (samples x columns); Octave reads them column-major: transpose.
x = s.samples.';
p = s.positions.';
printf("samples %d %d\n", rows(x), columns(x));
printf("time %d last %.17g\n", numel(s.time), s.time(end));
printf("positions %d %d\n", rows(p), columns(p));
printf("value %.17g %.17g %.17g\n", x(2, 2), x(end, 2), x(end, end));
