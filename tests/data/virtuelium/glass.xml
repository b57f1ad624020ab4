<material type="Dielectric">
  <entry wavelength="400" n="1.53"/>
  <entry wavelength="700" n="1.50"/>
</material>
