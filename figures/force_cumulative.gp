# theta_e and theta_ell from our packings (Eq. (08)): the cumulative C(x) of x = f/<f> of the
# extended and the localized contacts (one rule), each with its fitted power law C ~ x^(1+theta)
# over its window (solid), and the theory's slopes 1 + theta_e and 1 + theta_e/(2 + theta_e)
# through the fit at the top of each window (dashed). Draws only.
#   gnuplot -e "data='F.tsv'; out='F.png'; ttl='...'; fite=1; ae=..; the=..; loe=..; hie=..; fitl=1; al=..; thl=..; lol=..; hil=..; te=0.44; tl=0.18; rule='response'" force_cumulative.gp
# data blocks: 0 extended, 1 localized; columns f_over_mean, cumulative
set terminal pngcairo size 900,650 enhanced font "DejaVu Sans,11"
set output out
set logscale xy
set grid
set key bottom right box opaque
set title ttl noenhanced
set xlabel "f / <f>" noenhanced
set ylabel "cumulative C(f/<f>)" noenhanced
set yrange [*:1.2]
fit_e(x) = (x >= loe && x <= hie) ? ae * x**(1 + the) : 1/0
fit_l(x) = (x >= lol && x <= hil) ? al * x**(1 + thl) : 1/0
th_e(x) = (x <= hie) ? ae * hie**(1 + the) * (x / hie)**(1 + te) : 1/0
th_l(x) = (x <= hil) ? al * hil**(1 + thl) * (x / hil)**(1 + tl) : 1/0
set samples 400
plot data index 0 u 1:2 w p pt 7 ps 0.8 lc rgb "#d62728" t "extended (".rule." rule)", \
     data index 1 u 1:2 w p pt 5 ps 0.8 lc rgb "#1f77b4" t "localized (".rule." rule)", \
     (fite ? fit_e(x) : 1/0) w l lw 2 lc rgb "#d62728" t sprintf("fit: 1 + theta_e, theta_e = %.3f", the), \
     (fitl ? fit_l(x) : 1/0) w l lw 2 lc rgb "#1f77b4" t sprintf("fit: 1 + theta_l, theta_l = %.3f", thl), \
     (fite ? th_e(x) : 1/0) w l lw 1.5 dt 2 lc rgb "#d62728" t sprintf("theory theta_e = %.3f", te), \
     (fitl ? th_l(x) : 1/0) w l lw 1.5 dt 2 lc rgb "#1f77b4" t sprintf("theory theta_l = theta_e/(2+theta_e) = %.3f", tl)
