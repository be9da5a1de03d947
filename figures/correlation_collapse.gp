# The General row eps_v ~ L^-2 as a collapse (paper Fig. 6c,d): the relative-velocity
# autocorrelation C of pairs in contact against the strain lag (left) and against lag * L^2
# (right), one series per state point (blocks of the data file). Draws only.
#   gnuplot -e "data='F.tsv'; out='F.png'; ttl='...'; n=3; names='a b c'; frac=0.5" correlation_collapse.gp
# data blocks (separated by two blank lines): lag_strain, C, lag_strain * L^2
set terminal pngcairo size 1400,620 enhanced font "DejaVu Sans,11"
set output out
set multiplot layout 1,2 title ttl noenhanced
set logscale x
set format x "10^{%L}"
set grid
set key bottom left box opaque
set yrange [-0.2:1.05]
set ylabel "C (relative velocities of contacts)" noenhanced
set xlabel "strain lag" noenhanced
plot for [k=0:n-1] data index k u 1:2 w lp pt 7 ps 0.6 t word(names, k+1), \
     frac w l dt 3 lc rgb "gray40" t "decorrelation fraction"
set xlabel "strain lag * L^2" noenhanced
plot for [k=0:n-1] data index k u 3:2 w lp pt 7 ps 0.6 t word(names, k+1), \
     frac w l dt 3 lc rgb "gray40" t "decorrelation fraction"
unset multiplot
