<!-- A clear coat of n = 1.5 at every band, written for vitrail's tests -->
<material type="Dielectric">
  <entry wavelength="350" n="1.5"/>
  <entry wavelength="800" n="1.5"/>
</material>
